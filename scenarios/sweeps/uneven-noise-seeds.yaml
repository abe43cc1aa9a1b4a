# Monte Carlo over the camera noise on the paper's scenario 3 (uneven absorption): 8 seeds.
#   build/app/curesim sweep scenarios/sweeps/uneven-noise-seeds.yaml -j 2
# writes results/uneven-noise-seeds/run-0000.h5 ... run-0007.h5, summary.csv (one row per seed)
# and summary-stats.csv (mean and sample standard deviation over the seeds of every metric, e.g.
# cure_rms_deviation and cure_max_deviation); the uniformity statistics are also printed.
# The noise reaches the cure through the DEKF's estimate, which the MPC acts on (uneven.yaml runs
# both); with the perfect estimator or an open-loop scan the cure would not vary with the seed.
name: uneven-noise-seeds
scenario: ../uneven.yaml
seeds: {first: 1, count: 8}
