# Tiny FlowNet2-CSS (CL-VO's cascade at size tiny) pretrained on rendered flow:
#   clvo synth --preset flow --seed 100 --out runs/synth-flow --workers 2
#   clvo synth --preset flow-walk --seed 200 --out runs/synth-flow-walk --workers 2
#   clvo pretrain-flow --config configs/flownet2_tiny_synth.yaml
size: tiny
sets:
  - root: runs/synth-flow
    train: ["00", "01", "02", "03", "04", "05", "06"]
    val: ["07"]
  - root: runs/synth-flow-walk
    train: ["00", "01", "02"]
    val: ["03"]
stages:
  - {name: C, steps: 3000, lr: 3.0e-4}
  - {name: CS, steps: 1500, lr: 3.0e-4}
  - {name: CSS, steps: 1000, lr: 3.0e-4}
batch_size: 8
val_every: 250
half: true
out: runs/flownet2_tiny
