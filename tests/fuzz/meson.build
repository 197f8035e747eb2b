# libFuzzer harnesses for the scene parser, the PNG / ASC loaders and the
# saved-state parser.
# Built only with -Dfuzz=true and clang, normally together with
# -Db_sanitize=address,undefined (tools/test.sh: build-san). Suite 'fuzz':
# each target runs for LAVAFLOW_FUZZ_SECONDS (default 20) from its seeds.
# The PNG writer for the seed corpus and tests/test_bad_input.sh: any bit depth.
mkpng_exe = executable('mkpng', 'mkpng.c', include_directories : stb_inc, c_args : werror_args)

if get_option('fuzz')
  if cc.get_id() != 'clang'
    error('-Dfuzz=true needs clang: CC=clang-14 meson setup ...')
  endif
  # The parser and loaders again, with coverage instrumentation for libFuzzer.
  fuzz_io = static_library('lf_fuzz_io',
    files('../../src/util.c', '../../src/io/scene.c', '../../src/io/terrain.c', '../../src/io/state.c'),
    include_directories : [inc, stb_inc],
    c_args : werror_args + ['-fsanitize=fuzzer-no-link'])
  run_fuzz = find_program('run_fuzz.sh')
  foreach t : ['scene', 'png', 'asc', 'state']
    fuzz_exe = executable('fuzz_' + t, 'fuzz_' + t + '.c',
      link_with : fuzz_io,
      include_directories : [inc],
      c_args : werror_args + ['-fsanitize=fuzzer'],
      link_args : ['-fsanitize=fuzzer'],
      dependencies : [m_dep])
    fuzz_args = [fuzz_exe, meson.current_source_dir() / 'corpus' / t,
                 meson.current_build_dir() / 'work-' + t]
    dict = meson.current_source_dir() / t + '.dict'
    if import('fs').exists(t + '.dict')
      fuzz_args += dict
    endif
    test('fuzz_' + t, run_fuzz, args : fuzz_args, suite : 'fuzz', timeout : 180)
  endforeach
endif
