# Copy every problem file of the tree into OUT, flattened (tests/data/good/a.cfg becomes
# tests_data_good_a.cfg), plus one seed per problems/ file with a few --set lines after the
# "%%set" marker of fuzz_problem.c, so the override path starts from a valid input too.
file(GLOB_RECURSE seeds RELATIVE ${SRC} ${SRC}/problems/*.cfg ${SRC}/tests/data/*.cfg)
foreach(rel IN LISTS seeds)
  string(REPLACE "/" "_" flat "${rel}")
  configure_file(${SRC}/${rel} ${OUT}/${flat} COPYONLY)
endforeach()
file(GLOB problems ${SRC}/problems/*.cfg)
foreach(p IN LISTS problems)
  get_filename_component(name ${p} NAME_WE)
  file(READ ${p} text)
  file(WRITE ${OUT}/set_${name}.cfg "${text}%%set\nexcitation.speed_kmh=250\nbody.length_m=24\nanalysis.step_Hz=0.5\n")
endforeach()
