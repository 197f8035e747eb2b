lavaflow_exe = executable('lavaflow', 'lavaflow.c', dependencies : lavaflow_dep, install : true)
bench_exe = executable('lavaflow-bench', 'bench.c', dependencies : lavaflow_dep, install : true)
