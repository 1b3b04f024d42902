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
notes: |
  Every group has candidates consistent in all four of its cells, and the recommended settings make all 32 Table 6
  cells consistent (results/tuning/consistency.md). Where the process noise is the knob (DSN only, the 1e-8
  accelerometer) smaller values give smaller RMS until the CKF's NEES leaves its band: Orbit A DSN only stops at
  x0.56 (x0.32 fails two of the four cells), the others reach x0.18-x0.32; x0.18 is the edge of the grid for Orbit B
  DSN only and 1e-8, where a smaller value might do better still. With the 1e-9 and 1e-10 accelerometers the
  delta-V samples pin the stochastic accelerations and the process noise hardly moves RMS or NEES; what makes the
  1e-10 CKF consistent is the accelerometer's own weight: at x1 its NEES is 6.24 (A full), 4.72 (A reduced), 4.61
  and 4.79 (B) whatever the process noise, against a band reaching 4.70; sigma x10 (A) and x3.16 (B) bring it
  inside. The CKF's DSN innovations have the size it predicts in every candidate (NIS 1.000-1.009): the data alone
  do not discriminate here, NEES with the truth does. The accelerometer's innovations are far smaller than
  predicted (0.0007-0.06 at the 1e-9 and 1e-10 grades), the signature of a white stochastic acceleration standing
  in for errors correlated over hours (docs/weighting.md).
