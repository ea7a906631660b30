#!/usr/bin/env bash
set -u
R=/work/main/docs/results/kge/s14/run_tuned.sh
T=/work/wt/snap16  # a detached worktree of main at 1942c7b
O=/work/main/docs/results/kge/s16  # the runs were written to /tmp/s16/out, then copied here
mkdir -p $O
for run in 1 2 3; do
  bash $R $T $O/t2_1se_run$run --models analogy,complex --trials 20 --threads 2 --stop-repeats 5 --matmul-precision float32 --choose 1se
  bash $R $T $O/t2_best_run$run --models analogy,complex --trials 20 --threads 2 --stop-repeats 5 --matmul-precision float32 --choose best
done
for run in 1 2 3; do
  bash $R $T $O/epoch_t2_run$run --epoch-only --models analogy,complex,distmult,rescal --threads 2 --epoch-repeats 5
  bash $R $T $O/epoch_t1_run$run --epoch-only --models analogy,complex,distmult,rescal --threads 1 --epoch-repeats 5
done
bash $R $T $O/t2_1se_distmult --models distmult --trials 20 --threads 2 --stop-repeats 5 --choose 1se
bash $R $T $O/t2_best_distmult --models distmult --trials 20 --threads 2 --stop-repeats 5 --choose best
bash $R $T $O/t2_1se_rescal --models rescal --trials 6 --threads 2 --stop-repeats 5 --choose 1se
bash $R $T $O/t2_best_rescal --models rescal --trials 6 --threads 2 --stop-repeats 5 --choose best
echo done > $O/DONE
