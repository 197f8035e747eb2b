project('lavaflow', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 0.63',
  default_options : ['c_std=c11', 'warning_level=2', 'buildtype=debugoptimized', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')
add_project_arguments(cc.get_supported_arguments([
  '-Werror=vla', '-Werror=missing-prototypes', '-Werror=implicit-function-declaration',
  '-Werror=incompatible-pointer-types', '-Wno-unused-parameter', '-Wno-missing-field-initializers',
  '-D_POSIX_C_SOURCE=200809L', '-D_DEFAULT_SOURCE']), language : 'c')
add_project_arguments('-DLF_WG=' + get_option('workgroup_size'), language : 'c')
# Every target here (the library, its reference, the tools and tests) builds
# with -Werror on warning_level 2: a warning is a defect to fix, not to read
# past (a test's `return TEST_SUMMARY();` left out is one). Per target rather
# than the werror option, so that a build directory set up before holds it too.
werror_args = ['-Werror']

m_dep = cc.find_library('m')
dl_dep = cc.find_library('dl', required : false)
thread_dep = dependency('threads')
vulkan_headers = dependency('vulkan')   # headers only: each lf_context loads its own entry points
sdl2_dep = dependency('sdl2', required : get_option('viewer'))
# GeoTIFF in (src/io/geotiff.c, the library's only file that includes GDAL)
# and out (tools/geotiff_write.c, the tools' output).
gdal_dep = dependency('gdal', required : get_option('gdal'))

stb_inc = include_directories('/usr/include/stb')
if not cc.has_header('stb_image.h', include_directories : stb_inc)
  error('stb_image.h not found: install libstb-dev')
endif
# For the tools that are Vulkan hosts themselves (viewer, example host); the
# library does not use volk and defines no vk* or volk* symbol.
volk_src = '/usr/include/volk.c'

glslang = find_program('glslangValidator')

# The public include path is include/ alone; `inc` adds the library's own
# sources and the shader-shared headers, for the library, its CPU reference
# and the tools and tests that check internals on purpose.
public_inc = include_directories('include')
inc = include_directories('include', 'src', 'shaders/common')

subdir('shaders')

lf_sources = files(
  'src/util.c',
  'src/vk/context.c',
  'src/vk/resources.c',
  'src/sim/passes.c',
  'src/sim/graph.c',
  'src/sim/params.c',
  'src/sim/resources.c',
  'src/sim/advance.c',
  'src/sim/readback.c',
  'src/sim/state.c',
  'src/sim/frame.c',
  'src/sim/edit.c',
  'src/render/render.c',
  'src/render/camera.c',
  'src/io/scene.c',
  'src/io/terrain.c',
  'src/io/state.c',
)
lf_c_args = []
if gdal_dep.found()
  lf_sources += files('src/io/geotiff.c')
  lf_c_args += '-DLF_HAVE_GDAL=1'
endif

lf_core = static_library('lavaflow', lf_sources, shader_headers,
  include_directories : [inc, stb_inc],
  c_args : werror_args + ['-DVK_NO_PROTOTYPES', '-fvisibility=hidden'] + lf_c_args,
  dependencies : [vulkan_headers, m_dep, dl_dep, thread_dep, gdal_dep])

# What a host links: the library and include/lavaflow/lavaflow.h, nothing of src/.
lavaflow_dep = declare_dependency(link_with : lf_core,
  include_directories : public_inc,
  dependencies : [m_dep, dl_dep, thread_dep, gdal_dep.partial_dependency(links : true)])

# Internal, on purpose: the library plus src/ and shaders/common headers
# (struct lf_sim, stb), for tools and tests that reach past the public API.
# Not a dependency for hosts.
lavaflow_internal_dep = declare_dependency(link_with : lf_core,
  include_directories : [inc, stb_inc],
  compile_args : ['-DVK_NO_PROTOTYPES'],
  dependencies : [vulkan_headers, m_dep, dl_dep, thread_dep, gdal_dep])

# The CPU reference of the passes, for tests and the bench only: it is not
# part of the shipped library.
lf_ref = static_library('lf_ref', 'src/ref/ref.c', 'src/ref/ref_implicit.c', shader_headers,
  include_directories : [inc], c_args : werror_args)
lavaflow_ref_dep = declare_dependency(link_with : lf_ref, dependencies : lavaflow_internal_dep)

# The closed forms, case scenes and finite-volume references (tests/cases.h,
# tests/ref_film.h) that the validation tests and lavaflow-bench share: one
# copy for both.
lf_cases = static_library('lf_cases', 'tests/cases.c', 'tests/ref_film.c', include_directories : public_inc, c_args : werror_args,
  dependencies : m_dep)
cases_dep = declare_dependency(link_with : lf_cases, include_directories : [public_inc, include_directories('tests')],
  dependencies : m_dep)

subdir('tools')
subdir('tests')
