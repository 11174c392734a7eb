# FlowNet2-CSS at NVIDIA's widths (CL-VO's cascade at size full, 192x640 input) pretrained on
# rendered flow, for users with a GPU and without NVIDIA's checkpoints. Render at twice the input:
#   clvo synth --preset flow --size 384x1280 --frames 2000 --seed 100 --out runs/synth-flow-full --workers 8
#   clvo synth --preset flow-walk --size 384x1280 --frames 2000 --seed 200 --out runs/synth-flow-walk-full --workers 8
#   clvo pretrain-flow --config configs/flownet2_full_synth.yaml
# FlowNet2's own schedule is far longer (Chairs then Things3D, about 1.2 M steps a stage).
size: full
sets:
  - root: runs/synth-flow-full
    train: ["00", "01", "02", "03", "04", "05", "06"]
    val: ["07"]
  - root: runs/synth-flow-walk-full
    train: ["00", "01", "02"]
    val: ["03"]
stages:
  - {name: C, steps: 300000, lr: 1.0e-4}
  - {name: CS, steps: 200000, lr: 1.0e-4}
  - {name: CSS, steps: 200000, lr: 1.0e-4}
batch_size: 8
num_workers: 4
val_every: 2000
out: runs/flownet2_full
