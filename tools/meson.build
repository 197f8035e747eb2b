# The output files the tools write (tools/output.h: the output directory, the
# grid, CSV and PNG writers, GeoTIFF through GDAL): the tools' own, not the
# library's. Linked by the CLI and by the tests of the writers.
lf_tools_sources = files('output.c')
lf_tools_c_args = []
if gdal_dep.found()
  lf_tools_sources += files('geotiff_write.c')
  lf_tools_c_args += '-DLF_HAVE_GDAL=1'
endif
lf_tools = static_library('lf_tools', lf_tools_sources, c_args : werror_args + lf_tools_c_args,
  dependencies : lavaflow_internal_dep)
lavaflow_tools_dep = declare_dependency(link_with : lf_tools, include_directories : include_directories('.'),
  dependencies : lavaflow_internal_dep)
lavaflow_exe = executable('lavaflow', 'lavaflow.c', 'ensemble.c', 'render_map.c', 'plan_map.c', 'compare.c', 'tool_signals.c', c_args : werror_args,
                          dependencies : lavaflow_tools_dep, install : true)
# The bench draws its picture with tools/bench_svg.sh from the source tree.
bench_exe = executable('lavaflow-bench', 'bench.c', dependencies : [lavaflow_ref_dep, cases_dep], install : true,
                       c_args : werror_args + ['-DLAVAFLOW_SOURCE_ROOT="@0@"'.format(meson.project_source_root())])
if sdl2_dep.found()
  # A Vulkan host itself: its own calls go through volk, compiled in here.
  view_exe = executable('lavaflow-view', 'view.c', volk_src, c_args : werror_args, dependencies : [lavaflow_dep, vulkan_headers, sdl2_dep], install : true)
endif
subdir('example_host')
