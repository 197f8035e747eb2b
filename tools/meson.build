lavaflow_exe = executable('lavaflow', 'lavaflow.c', dependencies : lavaflow_internal_dep, install : true)
bench_exe = executable('lavaflow-bench', 'bench.c', dependencies : lavaflow_ref_dep, install : true)
if sdl2_dep.found()
  # Links the static library, whose volk function pointers it then shares.
  view_exe = executable('lavaflow-view', 'view.c', dependencies : [lavaflow_dep, vulkan_headers, sdl2_dep], install : true)
endif
subdir('example_host')
