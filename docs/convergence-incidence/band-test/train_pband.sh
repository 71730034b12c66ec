#!/bin/bash
# Issue 13 items 4 / 5: the paper-scale train sweep with the band test on the projective distance
# (--sdf-distance incidence-projective-band): ../train_incidence.sh with that distance and its own
# work folder (the same grid, 14 train scenes and inlier model), so that the two are compared by
# the benchmark's own gate rule on the train split. Resumable; $W/data links to the paper run's.
set -e
W=${W:-out/bench-recon-pband} DISTANCE=incidence-projective-band exec "$(dirname "$0")/../train_incidence.sh"
