# OSIRIS-REx Orbit A at Bennu, 2019-02-08 to 2019-02-12 (Rybak et al. 2023, Sec. 3; ../shared/FACTS.md).
name: orex_orbit_a
description: Orbit A, nominal radius 1.5 km, terminator plane, with imaging sweeps between the daily HGA passes
arc:
  start_utc: "2019-02-08T00:00:00"
  end_utc: "2019-02-12T00:00:00"
  grid_step_s: 60.0
bennu:
  gm_m3ps2: 4.8904809975        # FDS value, nasa/EMTG universe file (FACTS.md)
  reference_radius_m: 260.0     # uniform-density ellipsoid consistent with C20 (UNVERIFIED, FACTS.md)
  gravity_file: data/bennu_gravity_particles_deg10.csv
  albedo: 0.02                  # Rozitis et al. 2020
  emissivity: 0.95              # Rozitis et al. 2020
  ephemeris:
    source: builtin
    osculating:                 # ECLIPJ2000, from bennu_refdrmc_v1.bsp (FACTS.md)
      epoch_utc: "2019-02-10T00:00:00"
      a_au: 1.125910638
      e: 0.203731974
      i_deg: 6.034247
      raan_deg: 2.017468
      argp_deg: 66.304060
      mean_anomaly_deg: 24.939963
spacecraft:
  mass_kg: 1200.0               # UNVERIFIED (FACTS.md)
  plates:                       # study Table 3; optical coefficients of Ge Kapton MLI
    - {name: -X bus, normal_sc: [-1, 0, 0], area_m2: 4.8, specular: 0.408, diffuse: 0.102}
    - {name: +Y bus, normal_sc: [0, 1, 0], area_m2: 5.76, specular: 0.408, diffuse: 0.102}
    - {name: -Y bus, normal_sc: [0, -1, 0], area_m2: 5.76, specular: 0.408, diffuse: 0.102}
    - {name: +Z bus, normal_sc: [0, 0, 1], area_m2: 5.76, specular: 0.408, diffuse: 0.102}   # area UNVERIFIED
    - {name: -Z bus, normal_sc: [0, 0, -1], area_m2: 5.76, specular: 0.408, diffuse: 0.102}  # area UNVERIFIED
  dish: {diameter_m: 2.1, depth_m: 0.4, specular: 0.408, diffuse: 0.102}
  arrays: {area_each_m2: 4.25, front_specular: 0.088, front_diffuse: 0.022, back_specular: 0.0, back_diffuse: 0.05}
orbit:
  radius_m: 1500.0
  argument_of_latitude_deg: 0.0
attitude:
  daily_pass_start_h: 4.0
  pass_duration_h: 5.0
  slew_duration_s: 1200.0
  imaging_sweeps_per_day: 2
  imaging_sweep_duration_s: 3600.0
  imaging_sweep_amplitude_deg: 15.0
stations:                       # ITRF93, epoch 2003.0, DSN 810-005 module 301; add itrf93_velocity_mpy for plate motion (~1 m since 2003)
  - {name: DSS-14, itrf93_m: [-2353621.420, -4641341.472, 3677052.318]}
  - {name: DSS-25, itrf93_m: [-2355022.014, -4646953.204, 3669040.567]}
  - {name: DSS-26, itrf93_m: [-2354890.797, -4647166.328, 3668871.755]}
  - {name: DSS-34, itrf93_m: [-4461147.093, 2682439.239, -3674393.133]}
  - {name: DSS-35, itrf93_m: [-4461273.090, 2682568.925, -3674152.093]}
  - {name: DSS-36, itrf93_m: [-4461168.415, 2682814.657, -3674083.901]}
  - {name: DSS-43, itrf93_m: [-4460894.917, 2682361.507, -3674748.152]}
  - {name: DSS-54, itrf93_m: [4849434.488, -360723.8999, 4114618.835]}
  - {name: DSS-55, itrf93_m: [4849525.256, -360606.0932, 4114495.084]}
  - {name: DSS-63, itrf93_m: [4849092.518, -360180.3480, 4115109.251]}
  - {name: DSS-65, itrf93_m: [4849339.634, -360427.6637, 4114750.733]}
tracking:
  elevation_mask_deg: 10.0
  cadence_s: 60.0
  doppler_count_s: 60.0
  range_sigma_m: 3.0
  doppler_sigma_mps: 1.0e-4
  reduced_drop_passes: [3]      # the study's reduced-DSN case for Orbit A
  score_from_pass: 3            # the study scores Orbit A from the start of the 3rd pass
accelerometer:
  sample_s: 60.0
  substeps: 10                  # quadrature of the true delta-V every 6 s
truth:
  gravity_degree: 16
  synthetic_seed: 2019
filter:
  gravity_degree: 3
  gm_relative_offset: 0.0015
  gm_relative_sigma: 0.0015
  albedo: true
initial_errors:                 # 1 sigma per axis (study Sec. 4)
  position_sigma_m: 1.0
  velocity_sigma_mps: 1.0e-4
