/* A robust evaluation shared out over cooperating processes (eqtune_robust_share in
 * include/eqtune/robust.h): three threads stand for three processes, each evaluating its share
 * of the tasks, and the combination is a bitwise OR of their arrays behind barriers, as the
 * command line's MPI_Allreduce is. Every "process" must end with the serial result bit for
 * bit, on 1 and 2 threads each, and a failing task must give every one the serial message. */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eqtune/config.h"
#include "eqtune/robust.h"
#include "test_util.h"
#include "objective/objective_internal.h"

#define DATA EQTUNE_TEST_DATA_DIR
enum { PROCS = 3 };

/* The processes' arrays, OR-ed into each after every one has filled its own. */
typedef struct {
  pthread_barrier_t barrier;
  double *arrays[PROCS];
  size_t count[PROCS];
  int calls[PROCS];
} group;

typedef struct {
  group *g;
  size_t rank;
} member;

static eqtune_status combine_or(void *user, double *values, size_t count, eqtune_error *err) {
  (void)err;
  member *m = user;
  group *g = m->g;
  g->arrays[m->rank] = values;
  g->count[m->rank] = count;
  g->calls[m->rank]++;
  pthread_barrier_wait(&g->barrier);
  uint64_t *mine = malloc(count * sizeof *mine);
  if (!mine) abort();
  for (size_t i = 0; i < count; i++) {
    uint64_t bits = 0;
    for (int r = 0; r < PROCS; r++) {
      uint64_t b;
      memcpy(&b, &g->arrays[r][i], sizeof b);
      bits |= b;
    }
    mine[i] = bits;
  }
  pthread_barrier_wait(&g->barrier); /* every one has read every array */
  memcpy(values, mine, count * sizeof *mine);
  free(mine);
  return EQTUNE_OK;
}

/* A design that breaks one case (its body mass marks it): the body cannot have no bending
 * stiffness, so each of that case's tasks fails. */
static void break_laden(void *user, eqtune_vehicle *v, eqtune_equipment *eq) {
  (void)eq;
  const double *laden_mass_kg = user;
  if (v->body.mass_kg == *laden_mass_kg) v->body.bending_stiffness_Nm2 = -1.0;
}

typedef struct {
  const eqtune_robust_spec *spec;
  member m;
  eqtune_robust_share share;
  eqtune_design_fn design;
  void *design_user;
  eqtune_robust_result *r;
  eqtune_status st;
  eqtune_error err;
} proc;

static void *run_proc(void *arg) {
  proc *pr = arg;
  eqtune_robust_spec s = *pr->spec;
  pr->share = (eqtune_robust_share){pr->m.rank, PROCS, combine_or, &pr->m};
  s.share = &pr->share;
  eqtune_error_clear(&pr->err);
  pr->st = eqtune_robust_evaluate(&s, pr->design, pr->design_user, &pr->r, &pr->err);
  return NULL;
}

static int same_bits(const double *a, const double *b, size_t n) { return memcmp(a, b, n * sizeof *a) == 0; }

static int same_result(const eqtune_robust_result *a, const eqtune_robust_result *b) {
  const size_t K = EQTUNE_OBJECTIVE_COUNT;
  if (a->case_count != b->case_count || a->samples != b->samples || a->has_comfort != b->has_comfort) return 0;
  int ok = same_bits(&a->value, &b->value, 1) && same_bits(a->factors, b->factors, a->samples * a->draw_count);
  for (size_t c = 0; c < a->case_count; c++)
    ok &= same_bits(a->cases[c].nominal, b->cases[c].nominal, K) &&
          same_bits(a->cases[c].robust, b->cases[c].robust, K) &&
          same_bits(a->cases[c].values, b->cases[c].values, a->samples * K);
  return ok;
}

/* The spec evaluated by PROCS "processes" on `threads` threads each; each against `serial`
 * (or, serial NULL, failing with the serial message `serial_msg`). */
static void shared_run(const char *what, const eqtune_robust_spec *spec, long threads,
                       eqtune_design_fn design, void *design_user, const eqtune_robust_result *serial,
                       const char *serial_msg) {
  group g;
  memset(&g, 0, sizeof g);
  pthread_barrier_init(&g.barrier, NULL, PROCS);
  eqtune_robust_spec s = *spec;
  s.threads = threads;
  proc pr[PROCS];
  pthread_t th[PROCS];
  for (size_t r = 0; r < PROCS; r++) {
    pr[r] = (proc){&s, {&g, r}, {0}, design, design_user, NULL, EQTUNE_OK, {0}};
    pthread_create(&th[r], NULL, run_proc, &pr[r]);
  }
  for (size_t r = 0; r < PROCS; r++) pthread_join(th[r], NULL);
  char name[160];
  for (size_t r = 0; r < PROCS; r++) {
    snprintf(name, sizeof name, "%s, %ld thread(s), process %zu: combined once", what, threads, r);
    TEST_COND(name, g.calls[r] == 1 && g.count[r] == spec->case_count * (serial ? serial->samples + 1 : 41) * (EQTUNE_OBJECTIVE_COUNT + 1));
    if (serial) {
      snprintf(name, sizeof name, "%s, %ld thread(s), process %zu: the serial result bit for bit", what, threads, r);
      TEST_COND(name, pr[r].st == EQTUNE_OK && pr[r].r && same_result(pr[r].r, serial));
    } else {
      snprintf(name, sizeof name, "%s, %ld thread(s), process %zu: fails with the serial message", what, threads, r);
      TEST_COND(name, pr[r].st != EQTUNE_OK && !pr[r].r && strcmp(pr[r].err.msg, serial_msg) == 0);
      if (strcmp(pr[r].err.msg, serial_msg) != 0) printf("  got \"%s\"\n  want \"%s\"\n", pr[r].err.msg, serial_msg);
    }
    eqtune_robust_result_destroy(pr[r].r);
  }
  pthread_barrier_destroy(&g.barrier);
}

int main(void) {
  eqtune_problem *p = NULL;
  eqtune_error err;
  if (eqtune_problem_load(DATA "/good/robust-cases.cfg", 0, NULL, &p, &err) != EQTUNE_OK) {
    TEST_COND("robust-cases.cfg loads", 0);
    printf("  %s\n", err.msg);
    return test_report();
  }
  eqtune_objective_spec obj = {EQTUNE_OBJECTIVE_PEAK1, {1.0, 1.0}, NULL, NULL, 0, NULL};
  const eqtune_robust_spec rs = {p->case_count, p->cases, p->cases_mean, &p->scatter, p->statistic,
                                 &p->analysis, &obj, 1, NULL};
  eqtune_robust_result *serial = NULL;
  TEST_COND("robust-cases.cfg evaluates serially", eqtune_robust_evaluate(&rs, NULL, NULL, &serial, &err) == EQTUNE_OK);
  if (serial) {
    shared_run("robust-cases.cfg", &rs, 1, NULL, NULL, serial, NULL);
    shared_run("robust-cases.cfg", &rs, 2, NULL, NULL, serial, NULL);
  }
  eqtune_robust_result_destroy(serial);
  /* the second case fails from its nominal (task 41, on process 2): the others run it again
   * for its message */
  double laden_mass_kg = p->cases[1].vehicle.body.mass_kg;
  eqtune_robust_result *failed = NULL;
  eqtune_error serial_err;
  eqtune_error_clear(&serial_err);
  const eqtune_status st = eqtune_robust_evaluate(&rs, break_laden, &laden_mass_kg, &failed, &serial_err);
  TEST_COND("a broken case fails serially, naming the case", st != EQTUNE_OK && !failed && strstr(serial_err.msg, "\"laden\"") != NULL);
  if (st != EQTUNE_OK) {
    shared_run("a broken case", &rs, 1, break_laden, &laden_mass_kg, NULL, serial_err.msg);
    shared_run("a broken case", &rs, 2, break_laden, &laden_mass_kg, NULL, serial_err.msg);
  }
  eqtune_robust_result_destroy(failed);
  eqtune_problem_destroy(p);
  return test_report();
}
