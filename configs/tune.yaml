# Tuning from consistency: the Table 6 cells (both orbits, full and reduced DSN, DSN only and the three
# accelerometer grades, batch and CKF, 10 profiles) over a grid of two knobs: the process noise (a factor on each
# orbit's shipped value) and the accelerometer weight (a factor on its sigma; in DSN-only cells it does not apply,
# and those cells share one run). Per orbit and accelerometer grade, the tuning report takes the smallest-RMS
# candidate at which every cell of the group is consistent (NEES mean inside its 95 % band, >= 97 % of errors
# inside 3 sigma, the CKF's DSN innovations of the size it predicts), and writes the recommended settings as run
# files and as a study of the Table 6 cells:
#   slinav-opt study configs/tune.yaml --out results/tuning/search
#   slinav-opt study results/tuning/search/recommended.yaml --out results/tuning
base: orbit_a_batch.yaml
profiles: 10
report: tuning
axes:
  orbit:
    A: {problem: ../problems/orex_orbit_a.yaml, process_noise_sigma_mps2: 1.0e-8}
    B: {problem: ../problems/orex_orbit_b.yaml, process_noise_sigma_mps2: 5.0e-9}
  accelerometer_sigma_mps2: [null, 1.0e-8, 1.0e-9, 1.0e-10]
  dsn: [full, reduced]
  estimator: [batch, ckf]
  process_noise_sigma_mps2: {scale: [0.18, 0.32, 0.56, 1.0]}
  weights.accelerometer: {scale: [1.0, 3.16, 10.0]}
