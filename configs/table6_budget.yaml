# Error budget of Table 6: the DSN-only and 1e-9 cells of both orbits (full DSN, the study's filter),
# re-run with one truth refinement at a time made equal to the filter's model.
# Each item's contribution is the baseline RMS minus the RMS without that refinement.
#   slinav-opt study configs/table6_budget.yaml --out results/table6/budget
base: orbit_a_ckf.yaml
profiles: 10
report: budget
axes:
  orbit:
    A: {problem: ../problems/orex_orbit_a.yaml, process_noise_sigma_mps2: 1.0e-8}
    B: {problem: ../problems/orex_orbit_b.yaml, process_noise_sigma_mps2: 5.0e-9}
  accelerometer_sigma_mps2: [null, 1.0e-9]
variants:                 # the filter as the paper describes it in every variant (Gm not estimated, considered)
  baseline:         {estimator: ckf, parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}}
  sh_16x16:         {estimator: ckf, parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}, problem_overrides: {truth: {gravity_degree: 3}}}
  gm_error:         {estimator: ckf, parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}, problem_overrides: {filter: {gm_relative_offset: 0.0}}}
  self_shadowing:   {estimator: ckf, parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}, problem_overrides: {truth: {srp: {self_shadowing: false}}}}
  dish_bounce:      {estimator: ckf, parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}, problem_overrides: {truth: {srp: {single_bounce: false}}}}
  perturbed_optics: {estimator: ckf, parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}, problem_overrides: {truth: {srp: {optical_perturbation_rel: 0.0}}}}
  dish_facets:      {estimator: ckf, parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}, problem_overrides: {truth: {srp: {dish_facets_rings: 4, dish_facets_sectors: 8}}}}
  thermal_recoil:   {estimator: ckf, parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}, problem_overrides: {truth: {thermal: {enabled: false}}}}
  albedo_ir_facets: {estimator: ckf, parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}, problem_overrides: {truth: {body_facets: 48}}}
  all_equal:                          # every refinement off at once: what is left is noise and process noise
    estimator: ckf
    parameters: {gm: {mode: considered}, srp_scale: {mode: fixed}}
    problem_overrides:
      filter: {gm_relative_offset: 0.0}
      truth:
        gravity_degree: 3
        body_facets: 48
        thermal: {enabled: false}
        srp: {self_shadowing: false, single_bounce: false, optical_perturbation_rel: 0.0, dish_facets_rings: 4, dish_facets_sectors: 8}
