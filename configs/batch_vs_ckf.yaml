# Batch, CKF and CKF+smoother over the Table 6 cells (Gm and SRP scale estimated, as the shipped run files):
# accuracy, NEES, fraction inside 3 sigma, run time, and the cells where the estimators disagree.
#   slinav-opt study configs/batch_vs_ckf.yaml --out results/batch_vs_ckf
base: orbit_a_ckf.yaml
profiles: 10
report: estimators
axes:
  orbit:
    A: {problem: ../problems/orex_orbit_a.yaml, process_noise_sigma_mps2: 1.0e-8}
    B: {problem: ../problems/orex_orbit_b.yaml, process_noise_sigma_mps2: 5.0e-9}
  dsn: [full, reduced]
  accelerometer_sigma_mps2: [null, 1.0e-8, 1.0e-9, 1.0e-10]
  estimator: [batch, ckf, ckf+smoother]
variants:
  estimated:
    parameters: {gm: {mode: estimated}, srp_scale: {mode: estimated}}
