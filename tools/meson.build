lavaflow_exe = executable('lavaflow', 'lavaflow.c', 'ensemble.c', 'render_map.c', 'tool_signals.c', c_args : werror_args,
                          dependencies : lavaflow_internal_dep, install : true)
# The bench draws its picture with tools/bench_svg.sh from the source tree.
bench_exe = executable('lavaflow-bench', 'bench.c', dependencies : [lavaflow_ref_dep, cases_dep], install : true,
                       c_args : werror_args + ['-DLAVAFLOW_SOURCE_ROOT="@0@"'.format(meson.project_source_root())])
if sdl2_dep.found()
  # A Vulkan host itself: its own calls go through volk, compiled in here.
  view_exe = executable('lavaflow-view', 'view.c', volk_src, c_args : werror_args, dependencies : [lavaflow_dep, vulkan_headers, sdl2_dep], install : true)
endif
subdir('example_host')
