# Benchmarks: speed measured as ratios against a reference run in the same invocation.
add_subdirectory(vs-liggghts)
add_subdirectory(engine)
add_subdirectory(accuracy)
