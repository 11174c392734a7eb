#!/usr/bin/env bash
# How weights/clvo_tiny_synth.ckpt (2026-12-24; its config's exposure 2026-12-25) was made, from the
# repository root with ../shared/data/kitti_poses beside it (KITTI's ground-truth poses: the replayed motions only; no
# real frame is read). weights/clvo_tiny_synth.md gives the wall times and the rule that shipped it.
# Writes under runs/; the last step overwrites the shipped file.
set -euo pipefail
CLVO=.venv/bin/clvo
POSES=../shared/data/kitti_poses

# 60 randomized streets (00-57 train, 58-59 validation), 250 frames each at 128x384
$CLVO synth --preset randomized --seed 1000 --sequences 00-59 --out runs/synth-rand60 --workers 2 --no-progress

# 31 windows of 250 frames of KITTI's own motion, each rebased to the identity, named 60-90 in this
# order; never 06 or 01 (the real test clips), and from the validation replays' sequences (00 02 03
# 05 07 09 10, whose first 160 poses are replayed by benchmarks/shipped_validation.py) only after frame 200
.venv/bin/python - "$POSES" <<'EOF'
import sys
import numpy as np
from clvo.io import read_kitti_poses, write_kitti_poses
windows = {"00": [200, 1000, 1800, 2600, 3400, 4200], "02": [200, 1000, 1800, 2600, 3400, 4200], "03": [200, 500],
           "05": [200, 1000, 1800, 2500], "07": [200, 600, 850], "08": [800, 1600, 2400, 3200], "09": [200, 700, 1200],
           "10": [200, 700, 950]}
name = 60
for seq, starts in windows.items():
    T = read_kitti_poses(f"{sys.argv[1]}/{seq}.txt").poses
    for a in starts:
        write_kitti_poses(f"runs/synth-replay-src/{name}.txt", np.linalg.inv(T[a]) @ T[a : a + 250], fmt="%.9e")
        name += 1
EOF
for n in $(seq 60 90); do
    $CLVO synth --preset randomized --seed $((3000 + n)) --sequences $n --frames 250 --size 128x384 \
        --motion replay:runs/synth-replay-src/$n.txt --out runs/synth-replay/$n --no-progress --overwrite
done

# one KITTI-layout root holding both
mkdir -p runs/synth-mix/sequences runs/synth-mix/poses
for n in $(seq -f %02g 0 59); do
    ln -sfn ../../synth-rand60/sequences/$n runs/synth-mix/sequences/$n
    ln -sfn ../../synth-rand60/poses/$n.txt runs/synth-mix/poses/$n.txt
done
for n in $(seq 60 90); do
    ln -sfn ../../synth-replay/$n/sequences/$n runs/synth-mix/sequences/$n
    ln -sfn ../../synth-replay/$n/poses/$n.txt runs/synth-mix/poses/$n.txt
done

# tiny CL-VO, its cascade the shipped file's (frozen; the same cascade bit for bit in every model since 2026-12-19)
$CLVO train --config configs/clvo_demo.yaml model.freeze_flow=true data.root=runs/synth-mix \
    "data.train=[$(seq -s, -f %02g 0 57),$(seq -s, 60 90)]" "data.val=[58,59]" "data.test=[]" \
    data.per_sequence=80 curriculum.max_epochs=3 "data.augment.strides=[1]" seed=0 \
    flownet2_css=weights/clvo_tiny_synth.ckpt out=runs/ship-mix1
.venv/bin/python -c "from clvo.training.checkpoint import export_checkpoint as e; \
e('runs/ship-mix1/checkpoints/best.ckpt', 'weights/clvo_tiny_synth.ckpt')"
# the field of view its renders spanned at its input, which clvo infer, eval and adapt bring a wider
# camera to (the weights unchanged; weights/clvo_tiny_synth.md, "Cameras outside the field of view")
.venv/bin/python - <<'EOF'
import torch
from clvo.io.atomic import atomic_torch_save
ck = torch.load("weights/clvo_tiny_synth.ckpt", map_location="cpu", weights_only=False)
ck["clvo"]["config"]["data"].update(fov=[69.3, 94.4], fov_to="middle", fov_pad="none")
atomic_torch_save(ck, "weights/clvo_tiny_synth.ckpt")
EOF
# the mean grey its training frames had (its normaliser's mean), to which clvo infer, eval and adapt
# bring every frame by one gain (weights/clvo_tiny_synth.md, "Frames darker than its renders")
.venv/bin/python - <<'EOF'
import torch
from clvo.io.atomic import atomic_torch_save
ck = torch.load("weights/clvo_tiny_synth.ckpt", map_location="cpu", weights_only=False)
ck["clvo"]["config"]["data"]["exposure"] = round(sum(ck["clvo"]["normalizer"]["mean"]) / 3, 4)
atomic_torch_save(ck, "weights/clvo_tiny_synth.ckpt")
EOF
