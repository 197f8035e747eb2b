# The example game host (docs/INTEGRATION.md): its own device, render loop
# and shaders; lavaflow only records into its command buffers.
host_shaders = []
foreach s : ['host.vert', 'host.frag']
  name = s.replace('.', '_')
  host_shaders += custom_target('spv_' + name, input : s, output : name + '.spv.h',
    command : [glslang, '-V', '--target-env', 'vulkan1.3', '--quiet', '--vn', 'spv_' + name, '-o', '@OUTPUT@', '@INPUT@'])
endforeach
example_host_exe = executable('lavaflow-example-host', 'main.c', host_shaders, volk_src, c_args : werror_args, dependencies : [lavaflow_dep, vulkan_headers])
