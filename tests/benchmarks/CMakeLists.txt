# Google Benchmark programs (speed is measured here, never asserted in tests).
add_executable(elastosph_bench_sph bench_sph.cc)
target_compile_options(elastosph_bench_sph PRIVATE ${ELASTOSPH_FLAGS})
target_link_libraries(elastosph_bench_sph elastosph_lib benchmark::benchmark)
deal_ii_setup_target(elastosph_bench_sph)

add_executable(elastosph_bench_fem bench_fem.cc)
target_compile_options(elastosph_bench_fem PRIVATE ${ELASTOSPH_FLAGS})
target_link_libraries(elastosph_bench_fem elastosph_lib benchmark::benchmark)
deal_ii_setup_target(elastosph_bench_fem)
