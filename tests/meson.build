test_env = ['LAVAFLOW_VALIDATION=1']
# A test's main must return TEST_SUMMARY() (tests/testutil.h): with -Werror a
# main that calls it and drops the result does not compile. Checked here, with
# the right form as the control, so the guard itself cannot quietly go.
summary_ok = '#include "testutil.h"\nint main(void) { REQUIRE(1); return TEST_SUMMARY(); }\n'
summary_dropped = '#include "testutil.h"\nint main(void) { REQUIRE(1); TEST_SUMMARY(); return 0; }\n'
summary_args = werror_args + ['-Wall', '-Wextra', '-D_POSIX_C_SOURCE=200809L', '-D_DEFAULT_SOURCE']
if not cc.compiles(summary_ok, args : summary_args, include_directories : include_directories('.'),
                   name : 'return TEST_SUMMARY()') or \
   cc.compiles(summary_dropped, args : summary_args, include_directories : include_directories('.'),
               name : 'TEST_SUMMARY() dropped (must not compile)')
  error('tests/testutil.h: a main that drops TEST_SUMMARY()\'s result must fail to compile, and one that returns it must compile')
endif
# Build-time check: the public header compiles alone, with the public
# dependency's include path (no src/) and strict warnings.
static_library('lf_public_header', 'public_header.c', dependencies : lavaflow_dep,
  c_args : cc.get_supported_arguments(['-Werror', '-Wall', '-Wextra', '-Wpedantic', '-Wstrict-prototypes']))
test('kernels', executable('test_kernels', 'test_kernels.c', c_args : werror_args, dependencies : [lavaflow_internal_dep, cases_dep]), suite : 'unit', timeout : 300)
# The renderer's black-body table and crust fraction (shaders/common/lf_colour.h)
# against Planck's law integrated over the CIE 1931 colour-matching functions.
test('colour', executable('test_colour', 'test_colour.c', c_args : werror_args, dependencies : lavaflow_internal_dep), suite : 'unit')
# The crust's flow map (shaders/common/lf_crust.h): a plate pattern carried by a
# uniform flow moves by u dt (its cross-correlation peak), and not at all without one.
test('crust', executable('test_crust', 'test_crust.c', c_args : werror_args, dependencies : lavaflow_internal_dep), suite : 'unit')
# One check per simulation pass against the CPU reference (check_passes
# --list names them; --test-args='--filter NAME' runs one).
test('gpu_passes', executable('check_passes', 'check_passes.c', c_args : werror_args, dependencies : lavaflow_ref_dep),
  suite : 'gpu', env : test_env, timeout : 300)
# --camera auto's framing (tools/tool_common.h): a long flow is seen across its length and fills the frame.
test('camera_auto', executable('test_camera_auto', 'test_camera_auto.c', c_args : werror_args, dependencies : lavaflow_tools_dep),
     suite : 'unit')
test('io', executable('test_io', 'test_io.c', c_args : werror_args, dependencies : lavaflow_tools_dep), suite : 'unit')
# No tracked file refers to a path outside the repository (needs git and .git).
test('self_contained', find_program('test_self_contained.sh'), args : [meson.project_source_root()], suite : 'unit', timeout : 120)
test('doc_tables', find_program('test_doc_tables.sh'), args : [meson.project_source_root()], suite : 'unit')
# The finite-volume lubrication reference of the validation suite's slope case
# against Huppert's flat-ground law, its ledger and its own grid convergence.
test('ref_film', executable('test_ref_film', 'test_ref_film.c', c_args : werror_args, dependencies : cases_dep), suite : 'unit', timeout : 120)
# The 1D lubrication reference of a release (the bench's peer case) against its own
# grid and step, its volume and, late, Huppert's similarity solution.
test('ref_release', executable('test_ref_release', 'test_ref_release.c', c_args : werror_args, dependencies : cases_dep), suite : 'unit', timeout : 120)
test('implicit_ref', executable('test_implicit_ref', 'test_implicit_ref.c', c_args : werror_args, dependencies : [lavaflow_ref_dep, cases_dep]), suite : 'unit', timeout : 120)
validation_exe = executable('test_validation', 'test_validation.c', c_args : werror_args, dependencies : [lavaflow_dep, cases_dep])
foreach c : ['sheet', 'flux', 'volume', 'planar']
  foreach m : ['local', 'green']
    test('validation_' + c + '_' + m, validation_exe, args : [c, m], suite : 'validation', env : test_env, timeout : 900)
  endforeach
endforeach
# The implicit integrator (local, green) at its own steps within the same bounds, and a
# thick column's collapse at 100x the explicit diffusive bound.
foreach c : ['sheet', 'flux', 'volume', 'planar', 'column']
  foreach m : ['local', 'green']
    test('validation_' + c + '_' + m + '_implicit', validation_exe, args : [c, m, 'implicit'], suite : 'validation', env : test_env, timeout : 900)
  endforeach
endforeach
# A point source on a 5 degree plane against the finite-volume lubrication
# reference (tests/ref_film.c), length and width within 3 %, for both
# integrators.
foreach m : ['local', 'green']
  foreach i : ['explicit', 'implicit']
    test('validation_slope_' + m + '_' + i, validation_exe, args : ['slope', m, i], suite : 'validation', env : test_env, timeout : 900)
  endforeach
endforeach
# Convergence with spacing (the grid refined with the particles): the
# constant-volume front at 2, 1, 0.5 m and the constant-flux front at 2, 1.4,
# 1 m, each error at most half the coarsest, under a bound, at an asserted
# observed order (tests/test_validation.c, converge_case),
foreach c : ['converge_volume', 'converge_flux']
  foreach m : ['local', 'green']
    foreach i : ['explicit', 'implicit']
      test('validation_' + c + '_' + m + '_' + i, validation_exe, args : [c, m, i], suite : 'validation', env : test_env, timeout : 900)
    endforeach
  endforeach
endforeach
# The bench's peer case, its front against the 1D lubrication release at 2, 1.4, 1 m
# (local, both integrators: 10-20 s each on lavapipe)
foreach i : ['explicit', 'implicit']
  test('validation_converge_imex_local_' + i, validation_exe, args : ['converge_imex', 'local', i], suite : 'validation', env : test_env, timeout : 900)
endforeach
# and the bench's thick column at 2, 1, 0.5 m (local explicit, green implicit)
test('validation_converge_thick_local_explicit', validation_exe, args : ['converge_thick', 'local', 'explicit'], suite : 'validation', env : test_env, timeout : 900)
test('validation_converge_thick_green_implicit', validation_exe, args : ['converge_thick', 'green', 'implicit'], suite : 'validation', env : test_env, timeout : 900)
# and the bench's finite sheet's velocity against the lubrication PDE at 2, 1.4, 1 m (explicit)
test('validation_converge_sheet_local_explicit', validation_exe, args : ['converge_sheet', 'local', 'explicit'], suite : 'validation', env : test_env, timeout : 900)
# The bench's pond at 2, 1, 0.7 m once settled (250-600 s): level within 1 % of
# the depth at every spacing, the gridded and the particles' surface flat
# (local, implicit: a few seconds on lavapipe).
test('validation_pond_local_implicit', validation_exe, args : ['pond', 'local', 'implicit'], suite : 'validation', env : test_env, timeout : 900)
# A pool filled in a paraboloid bowl (a release, then effusion into it) at
# mu = 1000 Pa s with the implicit integrator: its level within 5 % of the
# volume-implied depth, flat (rms 2 %, no dome beyond 5 %), volume to 1e-4,
# and a bounded number of steps.
foreach m : ['local', 'green']
  test('validation_bowl_' + m + '_implicit', validation_exe, args : ['bowl', m, 'implicit'], suite : 'validation', env : test_env, timeout : 900)
endforeach
# A Bingham pile slumped to rest on a flat bed against the plastic shape
# h^2 = 2 H (R - r): rms radius within 1 %, centre thickness within 3 %; and
# both errors falling at least 2x from 1 m to 0.25 m spacing.
foreach m : ['local', 'green']
  test('validation_pile_' + m + '_implicit', validation_exe, args : ['pile', m, 'implicit'], suite : 'validation', env : test_env, timeout : 300)
  test('validation_pile_converge_' + m + '_implicit', validation_exe, args : ['pile_converge', m, 'implicit'], suite : 'validation', env : test_env, timeout : 300)
endforeach
# The planar Bingham dam break, seeded from an initial thickness grid, with
# and without a plateau left: the rms distance of the volume from the centre
# line within 2 % of the rest profile's at 0.25 m, the volume the grid's.
foreach m : ['local', 'green']
  test('validation_dam_' + m + '_implicit', validation_exe, args : ['dam', m, 'implicit'], suite : 'validation', env : test_env, timeout : 300)
endforeach
add_test_setup('default', is_default : true, exclude_suites : ['pending'])
test('cli', find_program('test_cli.sh'), args : [lavaflow_exe], suite : 'gpu', timeout : 300)
# The thickness rasters hold the lava (tests/test_raster.c): the thickness
# field, the surface image's thickness and the hazard maximum integrate to the
# particles' volume within 0.1 % on the default scene (to 300 s), a flat
# volume release and a flow over the map's edge; a release at rest has its
# exact footprint at a 1 cm threshold.
raster_exe = executable('test_raster', 'test_raster.c', c_args : werror_args, dependencies : lavaflow_ref_dep)
test('raster_default', raster_exe, args : ['default', meson.project_source_root() / 'assets' / 'default.ini'],
  suite : 'gpu', env : test_env, timeout : 600)
foreach c : ['volume', 'edge', 'footprint']
  test('raster_' + c, raster_exe, args : [c], suite : 'gpu', env : test_env, timeout : 300)
endforeach
# Terrain edits (tests/test_edit.c): a wall stops a flow, a trench captures
# one, terrain raised under a pool, and a scene's [edit] sections through the CLI.
edit_exe = executable('test_edit', 'test_edit.c', c_args : werror_args, dependencies : lavaflow_ref_dep)
foreach c : ['wall', 'trench', 'raise']
  test('edit_' + c, edit_exe, args : [c], suite : 'gpu', env : test_env, timeout : 300)
endforeach
test('edit_cli', edit_exe, args : ['cli', lavaflow_exe], suite : 'gpu', env : test_env, timeout : 300)
# lavaflow-bench on two cheap points: its CSV columns, the closed form, the picture, a bad --point.
test('bench', find_program('test_bench.sh'), args : [bench_exe], suite : 'gpu', timeout : 300)
# GeoTIFF in and out through GDAL: the writer and loader against GDAL's own
# API, then a GeoTIFF DEM through the CLI with run.grid_format = tif.
if gdal_dep.found()
  geotiff_exe = executable('test_geotiff', 'test_geotiff.c', c_args : werror_args, dependencies : lavaflow_tools_dep)
  test('geotiff', geotiff_exe, args : [meson.project_source_root() / 'assets' / 'st_helens_30m.png'],
    suite : 'unit')
  test('geotiff_cli', find_program('test_geotiff_cli.sh'), args : [lavaflow_exe, geotiff_exe],
    suite : ['gpu', 'san'], timeout : 300)
endif
test('interrupt', find_program('test_interrupt.sh'), args : [lavaflow_exe], suite : 'gpu', timeout : 300)
# lavaflow compare against hand-computed overlaps (no device needed).
test('compare', find_program('test_compare.sh'), args : [lavaflow_exe], suite : 'unit', timeout : 60)
# render-map --plan read back with stb_image at its layout's places: frame,
# scale bar, legend ramp against the published viridis, north arrow, ticks,
# vents (drawn on the CPU: no device needed).
test('plan_map', executable('test_plan_map', 'test_plan_map.c', c_args : werror_args, dependencies : lavaflow_internal_dep),
  args : [lavaflow_exe], suite : 'unit', timeout : 60)
# Saved states: save at t1, resume, byte-identical after t1; bad states refused in one line.
test('state', find_program('test_state.sh'), args : [lavaflow_exe], suite : 'gpu', timeout : 300)
# suite 'san' also: tools/test.sh runs it in build-san (ASan + UBSan), as the
# unit suite (which holds io and bad_input), for the ensemble's merge and resume.
test('ensemble', find_program('test_ensemble.sh'), args : [lavaflow_exe], suite : ['gpu', 'san'], timeout : 600)
# tools/slurm/ on a one-node Slurm cluster that the test starts and stops
# (root, and the Debian packages slurm-wlm and munge, which tools/setup.sh
# installs; without them the test fails and says why).
test('slurm', find_program('test_slurm.sh'), args : [lavaflow_exe, meson.project_source_root() / 'tools' / 'slurm'],
  suite : 'slurm', timeout : 300)
subdir('fuzz')
api_exe = executable('test_api', 'test_api.c', c_args : werror_args, dependencies : lavaflow_dep)
test('api', api_exe, suite : 'unit')
test('api_gpu', api_exe, args : ['--gpu'], suite : 'gpu', env : test_env, timeout : 300)
test('bad_input', find_program('test_bad_input.sh'), args : [lavaflow_exe, mkpng_exe], suite : 'unit', timeout : 300)
thermal_exe = executable('test_thermal', 'test_thermal.c', c_args : werror_args, dependencies : [lavaflow_dep, cases_dep])
foreach c : ['slab', 'cooling', 'pit', 'divert', 'channel']
  test('thermal_' + c, thermal_exe, args : [c], suite : 'thermal', env : test_env, timeout : 900)
endforeach
# Vent shapes and run ends (tests/test_vents.c): a fissure vent's volume
# ledger, its particles within width / 2 of the polyline and spread uniformly
# along it; [run] stop_when_still against a run without it sampled on the CPU.
vents_exe = executable('test_vents', 'test_vents.c', c_args : werror_args, dependencies : lavaflow_dep)
foreach c : ['fissure', 'still']
  test('vents_' + c, vents_exe, args : [c], suite : 'gpu', env : test_env, timeout : 300)
endforeach
stability_exe = executable('test_stability', 'test_stability.c', c_args : werror_args, dependencies : lavaflow_ref_dep)
foreach m : ['local', 'green', 'green_series', 'explicit', 'local_implicit']
  foreach e : ['isothermal', 'thermal', 'solidify']
    test('stability_' + m + '_' + e, stability_exe, args : [m, e], suite : 'stability', env : test_env, timeout : 600)
  endforeach
endforeach
auto_exe = executable('test_auto', 'test_auto.c', c_args : werror_args, dependencies : lavaflow_dep)
foreach c : ['sheet', 'pond', 'fill']
  test('auto_' + c, auto_exe, args : [c], suite : 'gpu', env : test_env, timeout : 300)
endforeach
test('effects', executable('test_effects', 'test_effects.c', c_args : werror_args, dependencies : lavaflow_internal_dep), suite : 'gpu', env : test_env, timeout : 300)
# The drop-in path as a game uses it: its own device and render loop, two frames
# in flight; checks its frame against the thickness grid, its recorded edits,
# vent changes and queries (against lf_sim_read_field and the ledger) and the
# validation layers.
test('example_host', example_host_exe, args : ['--frames', '40'], suite : 'gpu', env : test_env, timeout : 300)
# The same host recording lavaflow's own renderer, glow (bloom, tone map) on and
# switched off by the host: the glow only brightens, and the switch takes effect.
test('example_host_glow', example_host_exe, args : ['--frames', '40', '--look', 'lavaflow'], suite : 'gpu', env : test_env, timeout : 300)
test('example_host_no_glow', example_host_exe, args : ['--frames', '40', '--look', 'lavaflow', '--no-glow'], suite : 'gpu',
     env : test_env, timeout : 300)
if sdl2_dep.found()
  test('view', find_program('test_view.sh'), args : [view_exe], suite : 'gpu', timeout : 180)
endif
test('render', executable('test_render', 'test_render.c', c_args : werror_args, dependencies : lavaflow_internal_dep), suite : 'gpu', env : test_env, timeout : 300)
# The lava's edge against the particles' coverage contour, cooled rock against the
# terrain before the flow.
test('look', executable('test_look', 'test_look.c', c_args : werror_args, dependencies : lavaflow_internal_dep), suite : 'gpu', env : test_env, timeout : 300)
# A straight sheet edge at 20 degrees to a coarse grid drawn straight to under a
# quarter of a cell (the surface image alone steps by the cell), and frames
# byte-identical run to run.
test('edge', executable('test_edge', 'test_edge.c', c_args : werror_args, dependencies : lavaflow_internal_dep), suite : 'gpu',
     env : test_env, timeout : 300)
# The terrain's shadows against a CPU ray-march (a wall, and one raised by an
# edit), and frames byte-identical run to run.
test('shadow', executable('test_shadow', 'test_shadow.c', c_args : werror_args, dependencies : lavaflow_internal_dep), suite : 'gpu',
     env : test_env, timeout : 300)
# The crust moves with the flow in a rendered frame: a uniform sheet's two frames,
# 0.8 s apart, correlate best at u dt; without flow they are identical.
test('crust_render', executable('test_crust_render', 'test_crust_render.c', c_args : werror_args, dependencies : lavaflow_internal_dep), suite : 'gpu',
     env : test_env, timeout : 300)
test('frame', executable('test_frame', 'test_frame.c', c_args : werror_args, dependencies : lavaflow_internal_dep), suite : 'gpu', env : test_env, timeout : 300)
# A game's frame loop, two frames in flight: no submit of the library's own over
# 1000 frames with edits, vent changes and queries; queries against
# lf_sim_read_field; vents switched, moved and added; fixed steps at 30, 60 and
# 144 Hz byte-identical at 10 s.
test('interact', executable('test_interact', 'test_interact.c', c_args : werror_args, dependencies : lavaflow_internal_dep),
     suite : 'gpu', env : test_env, timeout : 300)
# The pass table's read/write lists against the SPIR-V the library embeds
# (tests/spirv_access.c reflects it), and every shader of shaders/sim/ has a row.
# The guard's own test passes (tests/data/*.comp), compiled as the simulation's are.
test_pass_spv = []
foreach n : ['helper_write', 'access_kinds']
  test_pass_spv += custom_target('spv_test_' + n, input : 'data' / n + '.comp',
    output : n + '.spv.h', depfile : n + '.spv.h.d', depends : glslang_depends,
    command : glslang_cmd + ['--vn', 'lf_spv_test_' + n, '--depfile', '@DEPFILE@', '-o', '@OUTPUT@', '@INPUT@'])
endforeach
passes_exe = executable('test_passes', 'test_passes.c', 'spirv_access.c', test_pass_spv,
  c_args : werror_args, dependencies : lavaflow_internal_dep)
test('passes', passes_exe, args : [meson.project_source_root()], suite : 'unit')
# The guard fed wrong rows must fail: the table with thickness's write of the
# thickness iterate dropped, and the test pass (which writes aux in a helper
# function) against a row without aux.
test('passes_planted_row', passes_exe, args : [meson.project_source_root(), '--plant-missing-write', 'thickness:AUX'],
  suite : 'unit', should_fail : true)
test('passes_helper_write', passes_exe, args : [meson.project_source_root(), '--helper-write-row'],
  suite : 'unit', should_fail : true)
# docs/FORMATS.md's key tables against the scene key table; `ninja -C build
# formats-keys` rewrites them from it.
scene_keys_exe = executable('scene_keys', 'scene_keys.c', c_args : werror_args, dependencies : lavaflow_internal_dep)
formats_md = meson.project_source_root() / 'docs' / 'FORMATS.md'
test('formats_keys', scene_keys_exe, args : ['--check', formats_md], suite : 'unit')
run_target('formats-keys', command : [scene_keys_exe, '--write', formats_md])
