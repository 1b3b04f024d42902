# Process-noise tuning from consistency: the Table 6 cells (both orbits, full and reduced DSN, DSN only and the
# three accelerometer grades, batch and CKF, 10 profiles) for five process-noise levels around each orbit's shipped
# value. Per orbit and accelerometer grade, the tuning report takes the smallest-RMS level at which every cell of
# the group is consistent (NEES mean inside its 95 % band, >= 97 % of errors inside 3 sigma), and writes the
# recommended settings as run files and as a study of the Table 6 cells:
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
  process_noise_sigma_mps2: {scale: [0.56, 1.0, 1.78, 3.16, 5.62]}
notes: |
  The process noise is the right knob without the accelerometer or with the 1e-8 one: every level from x0.56 to
  x3.16 is consistent in all cells and the smallest (the edge of the grid) gives the smallest RMS. With the 1e-9
  and 1e-10 accelerometers it is not a knob at all: the delta-V samples pin the stochastic accelerations, and RMS
  and NEES do not move with it (tuning.md: the same 1.37-1.38 m and 0.59-0.60 m at every level). What is left
  inconsistent, the CKF with the 1e-10 accelerometer (Orbit A full and reduced, Orbit B reduced: NEES 4.7-6.2
  against a band reaching 4.70), needs the accelerometer's own weight instead: the weighting sweep shows the CKF of
  Orbit A with the 1e-9 accelerometer at NEES 4.25 nominal and 2.8 with its sigma x10 (results/weighting).
