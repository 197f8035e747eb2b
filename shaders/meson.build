# Every pass is one .comp; glslangValidator turns it into a C header holding
# `static const uint32_t lf_spv_<name>[]`, with a depfile so editing an
# included header rebuilds only its users.
# The simulation passes are the rows of src/sim/passes.def (one per pass,
# each starting "LF_PASS(ID, name,"): the table is the only list of them.
fs = import('fs')
sim_shaders = []
foreach line : fs.read('../src/sim/passes.def').split('\n')
  if line.startswith('LF_PASS(')
    sim_shaders += line.split(',')[1].strip()
  endif
endforeach
# The renderer's stages (shaders/render/*.vert, *.frag): lf_spv_render_<name>_<stage>.
render_shaders = ['terrain.vert', 'terrain.frag', 'terrain_hdr.frag', 'lava.frag', 'lava_hdr.frag', 'particles.vert', 'particles.frag',
                  'hud.vert', 'hud.frag', 'post.vert', 'tonemap.frag', 'bloom.comp', 'terrain_light.comp', 'sky.frag', 'sky_hdr.frag', 'lava_light.comp',
                  'lava_splat.vert', 'lava_splat.frag']

# [input file, header name] for every stage
stages = []
foreach s : sim_shaders
  stages += [['sim' / s + '.comp', s]]
endforeach
foreach s : render_shaders
  stages += [['render' / s, 'render_' + s.replace('.', '_')]]
endforeach

# The simulation's buffers as GLSL, lf_buffers.glsl (their LF_B_* bindings
# and blocks), from the rows of src/sim/buffers.def: gen_buffers, built for
# the build machine, compiles the rows in, so editing one rebuilds the tool,
# then the header, then the shaders that include it (their depfiles).
gen_buffers = executable('gen_buffers', 'gen_buffers.c',
  include_directories : inc, c_args : werror_args, native : true, build_by_default : false)
lf_buffers_glsl = custom_target('lf_buffers_glsl',
  output : 'lf_buffers.glsl',
  command : [gen_buffers, '@OUTPUT@'])

# The glslang command of every stage; tests/meson.build compiles its
# test-only passes with it too: [glslang_cmd, '--vn', NAME, ...], with
# depends : glslang_depends (the generated header, for a clean build's order;
# its edits reach a stage through the depfile).
glslang_cmd = [glslang, '-V', '--target-env', 'vulkan1.1', '--quiet', '-DLF_WG=' + get_option('workgroup_size'),
               '-I' + meson.current_source_dir() / 'common', '-I' + meson.current_build_dir()]
glslang_depends = [lf_buffers_glsl]
shader_headers = []
foreach st : stages
  n = st[1]
  shader_headers += custom_target('spv_' + n,
    input : st[0],
    output : n + '.spv.h',
    depfile : n + '.spv.h.d',
    depends : glslang_depends,
    command : glslang_cmd + ['--vn', 'lf_spv_' + n, '--depfile', '@DEPFILE@', '-o', '@OUTPUT@', '@INPUT@'])
endforeach

# One header including every pass's SPIR-V, for the table in src/sim/passes.c.
spv_includes = []
foreach s : sim_shaders
  spv_includes += '#include "' + s + '.spv.h"'
endforeach
spv_conf = configuration_data()
spv_conf.set('INCLUDES', '\n'.join(spv_includes))
shader_headers += configure_file(input : 'lf_sim_spv.h.in', output : 'lf_sim_spv.h', configuration : spv_conf)
