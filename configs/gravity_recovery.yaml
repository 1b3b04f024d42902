# Gravity recovery with an accelerometer: both orbits, DSN only and DSN + the 1e-8/1e-9/1e-10 accelerometer,
# batch and CKF, 10 profiles, estimating Gm, C20, C22, S22 and C30 (normalized) with the SRP scale. The
# coefficients' a priori values are drawn about the truth with their a priori sigma (a Monte Carlo of the a priori
# uncertainty); Gm keeps the problem's 0.15 % offset.
#   slinav-opt study configs/gravity_recovery.yaml --out results/gravity
base: orbit_a_batch.yaml
profiles: 10
report: gravity
axes:
  orbit:
    A: {problem: ../problems/orex_orbit_a.yaml, process_noise_sigma_mps2: 1.0e-8}
    B: {problem: ../problems/orex_orbit_b.yaml, process_noise_sigma_mps2: 5.0e-9}
  accelerometer_sigma_mps2: [null, 1.0e-8, 1.0e-9, 1.0e-10]
  estimator: [batch, ckf]
variants:
  recovery:
    parameters:
      gm: {mode: estimated}
      srp_scale: {mode: estimated, sigma: 0.1}
      c20: {mode: estimated, sigma: 0.005, a_priori_error: drawn}
      c22: {mode: estimated, sigma: 0.005, a_priori_error: drawn}
      s22: {mode: estimated, sigma: 0.005, a_priori_error: drawn}
      c30: {mode: estimated, sigma: 0.005, a_priori_error: drawn}
