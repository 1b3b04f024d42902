# Measurement weighting and process noise: DSN range, Doppler and accelerometer weight multipliers from 0.1 to 10
# and the stochastic-acceleration sigma over two decades around each orbit's shipped value, both orbits, the 1e-9
# accelerometer, batch and CKF, 10 profiles. Every pair of knobs on its 3 x 3 log grid with the other two at nominal
# (pairs:), so each heat map is a full grid. Gm and SRP scale estimated, as the shipped run files.
#   slinav-opt study configs/weighting_sweep.yaml --out results/weighting
base: orbit_a_batch.yaml
profiles: 10
report: weighting
axes:
  orbit:
    A: {problem: ../problems/orex_orbit_a.yaml, process_noise_sigma_mps2: 1.0e-8}
    B: {problem: ../problems/orex_orbit_b.yaml, process_noise_sigma_mps2: 5.0e-9}
  estimator: [batch, ckf]
  weights.range: [0.1, 1.0, 10.0]
  weights.doppler: [0.1, 1.0, 10.0]
  weights.accelerometer: [0.1, 1.0, 10.0]
  process_noise_sigma_mps2: {scale: [0.1, 1.0, 10.0]}
pairs:
  weights.range: 1.0
  weights.doppler: 1.0
  weights.accelerometer: 1.0
  process_noise_sigma_mps2: 1.0
