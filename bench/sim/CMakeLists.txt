legi_add_bench(sim_bench SOURCES sim_bench.cc LIBS legi_sim)
