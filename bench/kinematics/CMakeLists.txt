legi_add_bench(ik_bench SOURCES ik_bench.cc LIBS legi_kinematics)
