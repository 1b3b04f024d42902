#!/usr/bin/env bash
# Regenerates every single-run reference output in results/ (under a minute on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
slinav-opt env problems/orex_orbit_a.yaml --out results/env_orbit_a
slinav-opt env problems/orex_orbit_b.yaml --out results/env_orbit_b
slinav-opt models problems/orex_orbit_a.yaml --out results/models_orbit_a
slinav-opt models problems/orex_orbit_b.yaml --out results/models_orbit_b
slinav-opt run configs/orbit_a_batch.yaml --out results/orbit_a_batch
slinav-opt run configs/orbit_b_batch.yaml --out results/orbit_b_batch
slinav-opt compare configs/orbit_a_batch.yaml --out results/compare_orbit_a
slinav-opt compare configs/orbit_b_batch.yaml --out results/compare_orbit_b
