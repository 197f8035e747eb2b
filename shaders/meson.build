# Every pass is one .comp; glslangValidator turns it into a C header holding
# `static const uint32_t lf_spv_<name>[]`, with a depfile so editing an
# included header rebuilds only its users.
sim_shaders = [
  'step_begin', 'grid_key', 'scan_reduce', 'scan_top', 'scan_down', 'grid_scatter',
  'grid_cell_sort', 'grid_reorder', 'thickness', 'gradient', 'velocity', 'step_end',
  'advect', 'emit', 'field', 'terrain_gradient', 'heat', 'solidify_plan', 'deposit',
  'frame_begin', 'surface', 'tile_mark', 'tile_list',
]
# The renderer's stages (shaders/render/*.vert, *.frag): lf_spv_render_<name>_<stage>.
render_shaders = ['terrain.vert', 'terrain.frag', 'lava.frag', 'particles.vert', 'particles.frag',
                  'hud.vert', 'hud.frag']

# [input file, header name] for every stage
stages = []
foreach s : sim_shaders
  stages += [['sim' / s + '.comp', s]]
endforeach
foreach s : render_shaders
  stages += [['render' / s, 'render_' + s.replace('.', '_')]]
endforeach

shader_headers = []
foreach st : stages
  n = st[1]
  shader_headers += custom_target('spv_' + n,
    input : st[0],
    output : n + '.spv.h',
    depfile : n + '.spv.h.d',
    command : [glslang, '-V', '--target-env', 'vulkan1.1', '--quiet', '-DLF_WG=' + get_option('workgroup_size'),
               '-I' + meson.current_source_dir() / 'common',
               '--vn', 'lf_spv_' + n, '--depfile', '@DEPFILE@', '-o', '@OUTPUT@', '@INPUT@'])
endforeach
