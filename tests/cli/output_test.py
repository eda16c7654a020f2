#!/usr/bin/env python3
"""--output FILE against the kinds of FILE a user can name (output.c):

  - a symbolic link: written through, the link kept, its target (in another directory) replaced,
    no temporary file left in either directory;
  - an existing 0600 file stays 0600 (and, run as root, a file of another user keeps its owner);
  - a private character device node like /dev/full (mknod DIR/full c 1 7): "No space left on
    device", exit 1, and the node is still a device (reported as skipped, exit 77, where mknod
    is not permitted);
  - a FIFO with a reader: the reader gets the document, the FIFO stays a FIFO;
  - a link into /proc (DIR/out -> /proc/self/fd/1, where /dev/stdout leads): written in place,
    the output arrives on stdout;
  - a 250-character file name (the temporary must not push it past NAME_MAX);
  - SIGHUP or SIGTERM during a long `sweep --output F`: exit non-zero (or death by the signal),
    no temporary file left; a second SIGTERM kills at once (death by the signal), also leaving
    nothing;
  - a directory the user cannot write: exit 1 or 2, a message naming the path.

The real /dev/full and /dev/stdout are not used: an eqtune that renames over its destination
(the old one did) would replace them for the whole machine.

usage: output_test.py EQTUNE SOURCE_DIR
Prints "N passed, N failed"; exit status 1 on any failure.
"""
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish, skip  # noqa: E402

EXE, SRC = sys.argv[1], sys.argv[2]
PAPER = os.path.join(SRC, "problems", "paper.cfg")
SMALL = ["--set", "analysis.step_Hz=0.5", "--set", "analysis.response_step_m=1"]


def run(*args, **kw):
    kw.setdefault("timeout", 120)
    return eqtest.run(EXE, *args, **kw)


def peaks(output, **kw):
    return run("peaks", PAPER, *SMALL, "--output", output, **kw)


def listing(d):
    return sorted(os.listdir(d))


def main():
    base = tempfile.mkdtemp(prefix="eqtune-output-")
    os.chmod(base, 0o755)  # the unprivileged run below must reach its subdirectory
    rc, expected, err = run("peaks", PAPER, *SMALL)
    check(rc == 0 and expected, "peaks on stdout: %d %s" % (rc, err))

    # ---- a symbolic link: written through, kept
    d1, d2 = os.path.join(base, "links"), os.path.join(base, "targets")
    os.mkdir(d1)
    os.mkdir(d2)
    target = os.path.join(d2, "real.txt")
    with open(target, "w") as f:
        f.write("old\n")
    link = os.path.join(d1, "link.txt")
    os.symlink(os.path.relpath(target, d1), link)
    rc, out, err = peaks(link)
    check(rc == 0, "symlink: exit %d %s" % (rc, err))
    check(os.path.islink(link), "symlink: the link was replaced by a file")
    with open(target) as f:
        check(f.read() == expected, "symlink: the target does not hold the output")
    check(listing(d1) == ["link.txt"] and listing(d2) == ["real.txt"],
          "symlink: files left behind: %s %s" % (listing(d1), listing(d2)))
    # a dangling link: its target is created, the link kept
    dangling = os.path.join(d1, "dangling.txt")
    os.symlink(os.path.join(d2, "new.txt"), dangling)
    rc, out, err = peaks(dangling)
    check(rc == 0 and os.path.islink(dangling) and os.path.isfile(os.path.join(d2, "new.txt")),
          "dangling symlink: exit %d, link kept, target created (%s)" % (rc, err))

    # ---- an existing file keeps its mode
    d = os.path.join(base, "mode")
    os.mkdir(d)
    priv = os.path.join(d, "private.txt")
    with open(priv, "w") as f:
        f.write("secret\n")
    os.chmod(priv, 0o600)
    rc, out, err = peaks(priv)
    check(rc == 0, "0600 file: exit %d %s" % (rc, err))
    check(stat.S_IMODE(os.stat(priv).st_mode) == 0o600,
          "0600 file: mode now %o" % stat.S_IMODE(os.stat(priv).st_mode))
    with open(priv) as f:
        check(f.read() == expected, "0600 file: contents")
    os.chmod(priv, 0o640)
    rc, out, err = peaks(priv)
    check(rc == 0 and stat.S_IMODE(os.stat(priv).st_mode) == 0o640, "0640 file stays 0640")
    if os.geteuid() == 0:  # the owner too, where permitted (root may give files away)
        os.chown(priv, 65534, 65534)
        rc, out, err = peaks(priv)
        st = os.stat(priv)
        check(rc == 0 and (st.st_uid, st.st_gid) == (65534, 65534),
              "owner kept: exit %d, now %d:%d" % (rc, st.st_uid, st.st_gid))
    check(listing(d) == ["private.txt"], "mode: files left behind: %s" % listing(d))

    # ---- a character device (a private /dev/full)
    d = os.path.join(base, "dev")
    os.mkdir(d)
    full = os.path.join(d, "full")
    try:
        os.mknod(full, 0o666 | stat.S_IFCHR, os.makedev(1, 7))
    except (PermissionError, OSError) as e:
        skip("the device test (mknod %s c 1 7 not permitted: %s)" % (full, e))
    else:
        rc, out, err = peaks(full)
        check(rc == 1, "device: exit %d, expected 1" % rc)
        check("no space left on device" in err.lower(), "device: message %r" % err)
        check(full in err, "device: the message names the path: %r" % err)
        check(stat.S_ISCHR(os.lstat(full).st_mode), "device: no longer a character device")
        check(listing(d) == ["full"], "device: files left behind: %s" % listing(d))

    # ---- a FIFO with a reader
    d = os.path.join(base, "fifo")
    os.mkdir(d)
    fifo = os.path.join(d, "pipe")
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a reader, so the writer's open returns
    try:
        rc, out, err = peaks(fifo, timeout=60)
        data = b""
        while True:
            try:
                chunk = os.read(reader, 65536)
            except BlockingIOError:
                break
            if not chunk:
                break
            data += chunk
    except subprocess.TimeoutExpired:
        rc, data, err = "timeout", b"", ""
    finally:
        os.close(reader)
    check(rc == 0, "FIFO: exit %s %s" % (rc, err))
    check(data.decode() == expected, "FIFO: the reader got %d bytes, expected %d"
          % (len(data), len(expected)))
    check(stat.S_ISFIFO(os.lstat(fifo).st_mode), "FIFO: no longer a FIFO")
    check(listing(d) == ["pipe"], "FIFO: files left behind: %s" % listing(d))

    # ---- a link to /proc/self/fd/1 (as /dev/stdout is): the output arrives on stdout
    d = os.path.join(base, "proc")
    os.mkdir(d)
    out_link = os.path.join(d, "out")
    os.symlink("/proc/self/fd/1", out_link)
    rc, out, err = peaks(out_link)
    check(rc == 0 and out == expected, "link to /proc/self/fd/1: exit %d, %d bytes on stdout %s"
          % (rc, len(out), err))
    check(os.path.islink(out_link) and listing(d) == ["out"],
          "link to /proc/self/fd/1: replaced or files left: %s" % listing(d))

    # ---- a name near NAME_MAX
    d = os.path.join(base, "long")
    os.mkdir(d)
    long_name = os.path.join(d, "a" * 250)
    rc, out, err = peaks(long_name)
    check(rc == 0, "250-character name: exit %d %s" % (rc, err))
    check(os.path.isfile(long_name) and open(long_name).read() == expected,
          "250-character name: contents")
    check(listing(d) == ["a" * 250], "250-character name: files left behind")

    # ---- signals during a long sweep
    for sig, twice in ((signal.SIGHUP, False), (signal.SIGTERM, False), (signal.SIGTERM, True)):
        name = signal.Signals(sig).name + (" twice" if twice else "")
        d = os.path.join(base, "sig-" + name.replace(" ", "-"))
        os.mkdir(d)
        dest = os.path.join(d, "rows.csv")
        # twice: blocks of rows several seconds long, so that the second signal surely comes
        # while the first is still waiting for the block to end
        fine = ["--set", "analysis.step_Hz=0.0005", "--set", "analysis.scan=grid"] if twice else []
        grid = "eq1.position_m=1:24:%s" % ("0.01" if twice else "0.001")  # < 1800 s of work
        p = subprocess.Popen([EXE, "sweep", PAPER, *fine, "--vary", grid,
                              "--format", "csv", "--quiet", "--output", dest],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                             start_new_session=True)  # no terminal: the SIGHUP is ours alone
        deadline = time.time() + 60
        while time.time() < deadline and not listing(d) and p.poll() is None:
            time.sleep(0.05)
        started = bool(listing(d))
        check(started, "%s: no temporary file appeared while the sweep ran" % name)
        time.sleep(0.3)
        p.send_signal(sig)
        if twice:
            # not at once: two SIGTERMs pending together are delivered as one; a block is
            # several seconds long, so the second still comes before the sweep stops
            time.sleep(1.0)
            p.send_signal(sig)
        try:
            _, err = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            _, err = p.communicate()
            check(False, "%s: the sweep did not stop" % name)
        check(p.returncode != 0, "%s: exit %d, expected non-zero" % (name, p.returncode))
        if twice:  # the second signal does not wait for the block: death by the signal
            check(p.returncode == -sig, "%s: exit %d, expected death by the signal (%d)"
                  % (name, p.returncode, -sig))
        check(listing(d) == [], "%s: files left behind: %s" % (name, listing(d)))

    # ---- an unwritable directory (as root: run unprivileged, root writes anywhere)
    d = os.path.join(base, "readonly")
    os.mkdir(d)
    os.chmod(d, 0o555)
    dest = os.path.join(d, "out.txt")
    kw = {}
    if os.geteuid() == 0:
        kw["preexec_fn"] = lambda: (os.setgid(65534), os.setuid(65534))
    try:
        rc, out, err = peaks(dest, **kw)
    except (PermissionError, OSError) as e:
        rc, out, err = None, "", str(e)
    if rc is None:
        skip("the unwritable-directory test (cannot run unprivileged: %s)" % err)
    else:
        check(rc in (1, 2), "unwritable directory: exit %d %s" % (rc, err))
        check(dest in err and "ermission denied" in err,
              "unwritable directory: the message names the path: %r" % err)
        check(listing(d) == [], "unwritable directory: files left behind")
    os.chmod(d, 0o755)

    shutil.rmtree(base)
    sys.exit(finish())


main()
