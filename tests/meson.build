test_env = ['LAVAFLOW_VALIDATION=1']
test('kernels', executable('test_kernels', 'test_kernels.c', dependencies : lavaflow_dep), suite : 'unit')
test('gpu_passes', executable('test_gpu_passes', 'test_gpu_passes.c', dependencies : lavaflow_dep),
  suite : 'gpu', env : test_env, timeout : 300)
