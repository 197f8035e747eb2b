# Every pass is one .comp; glslangValidator turns it into a C header holding
# `static const uint32_t lf_spv_<name>[]`, with a depfile so editing an
# included header rebuilds only its users.
sim_shaders = [
  'step_begin', 'grid_key', 'scan_reduce', 'scan_top', 'scan_down', 'grid_scatter',
  'grid_cell_sort', 'grid_reorder', 'thickness', 'gradient', 'velocity', 'step_end',
  'advect', 'emit', 'field', 'terrain_gradient', 'heat', 'solidify_plan', 'deposit',
  'frame_begin', 'surface', 'tile_mark', 'tile_list',
]
shader_headers = []
foreach s : sim_shaders
  shader_headers += custom_target('spv_' + s,
    input : 'sim' / s + '.comp',
    output : s + '.spv.h',
    depfile : s + '.spv.h.d',
    command : [glslang, '-V', '--target-env', 'vulkan1.1', '--quiet', '-DLF_WG=' + get_option('workgroup_size'),
               '-I' + meson.current_source_dir() / 'common',
               '--vn', 'lf_spv_' + s, '--depfile', '@DEPFILE@', '-o', '@OUTPUT@', '@INPUT@'])
endforeach

# The renderer's stages (shaders/render/*.vert, *.frag): lf_spv_render_<name>_<stage>.
render_shaders = ['terrain.vert', 'terrain.frag', 'lava.frag', 'particles.vert', 'particles.frag',
                  'hud.vert', 'hud.frag']
foreach s : render_shaders
  n = 'render_' + s.replace('.', '_')
  shader_headers += custom_target('spv_' + n,
    input : 'render' / s,
    output : n + '.spv.h',
    depfile : n + '.spv.h.d',
    command : [glslang, '-V', '--target-env', 'vulkan1.1', '--quiet', '-DLF_WG=' + get_option('workgroup_size'),
               '-I' + meson.current_source_dir() / 'common',
               '--vn', 'lf_spv_' + n, '--depfile', '@DEPFILE@', '-o', '@OUTPUT@', '@INPUT@'])
endforeach
