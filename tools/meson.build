lavaflow_exe = executable('lavaflow', 'lavaflow.c', dependencies : lavaflow_dep, install : true)
