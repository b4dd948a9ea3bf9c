# Google Benchmark programs (configure with -DVIBISO_BUILD_BENCH=ON; `make bench` runs
# bench/run.sh on the build directory). Peer scripts live in bench/peers/.
add_executable(ingest_bench ingest_bench.cc)
target_link_libraries(ingest_bench PRIVATE vibiso::files benchmark::benchmark)
add_executable(arx_bench arx_bench.cc)
target_link_libraries(arx_bench PRIVATE vibiso::ident benchmark::benchmark)
add_executable(arx_fit arx_fit.cc)
target_link_libraries(arx_fit PRIVATE vibiso::ident)
add_executable(me_lms_bench me_lms_bench.cc)
target_link_libraries(me_lms_bench PRIVATE vibiso::control vibiso::replay vibiso::scenario vibiso::files vibiso::plant
  benchmark::benchmark)
add_executable(rc_bench rc_bench.cc)
target_link_libraries(rc_bench PRIVATE vibiso::control vibiso::dsp benchmark::benchmark)
add_executable(riccati_bench riccati_bench.cc)
target_link_libraries(riccati_bench PRIVATE vibiso::control benchmark::benchmark)
foreach(bench ingest_bench arx_bench arx_fit me_lms_bench rc_bench riccati_bench)
  vibiso_use_pch(${bench} LIB)
endforeach()
