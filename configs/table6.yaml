# The study's Table 6 (Rybak et al. 2023): both orbits x full/reduced DSN x four accelerometer grades,
# 10 Monte Carlo profiles, batch and the study's estimator (the forward CKF), in two variants.
#   slinav-opt study configs/table6.yaml --out results/table6
base: orbit_a_ckf.yaml
profiles: 10
report: table6
axes:
  orbit:                              # each orbit with its own process noise (as in configs/orbit_*_*.yaml)
    A: {problem: ../problems/orex_orbit_a.yaml, process_noise_sigma_mps2: 1.0e-8}
    B: {problem: ../problems/orex_orbit_b.yaml, process_noise_sigma_mps2: 5.0e-9}
  dsn: [full, reduced]
  accelerometer_sigma_mps2: [null, 1.0e-8, 1.0e-9, 1.0e-10]
  estimator: [batch, ckf]
variants:
  study:                              # the filter as the paper describes it: Gm 0.15 % off, not estimated
    batch: {estimate: [], consider: [gm]}   # Gm's 0.15 % a priori sigma considered in the covariance
  estimated:                          # Gm and the SRP scale estimated, as the shipped run files
    batch: {estimate: [gm, srp_scale], consider: []}
