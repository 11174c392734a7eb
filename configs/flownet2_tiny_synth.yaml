# Tiny FlowNet2-CSS (CL-VO's cascade at size tiny) pretrained on rendered flow:
#   clvo synth --preset flow --seed 100 --out runs/synth-flow --workers 2
#   clvo synth --preset flow-walk --seed 200 --out runs/synth-flow-walk --workers 2
#   clvo synth --preset flow-street --seed 300 --out runs/synth-flow-street --workers 2
#   clvo synth --preset flow-corridor --seed 400 --out runs/synth-flow-corridor --workers 2
#   clvo pretrain-flow --config configs/flownet2_tiny_synth.yaml
size: tiny
sets:
  - root: runs/synth-flow
    train: ["00", "01", "02", "03", "04", "05", "06"]
    val: ["07"]
  - root: runs/synth-flow-walk
    train: ["00", "01", "02"]
    val: ["03"]
  - root: runs/synth-flow-street
    train: ["00", "01", "02", "03", "04", "05", "06"]
    val: ["07"]
  - root: runs/synth-flow-corridor
    train: ["00", "01", "02"]
    val: ["03"]
stages:
  - {name: C, steps: 12000, lr: 3.0e-4}
  - {name: CS, steps: 6000, lr: 3.0e-4}
  - {name: CSS, steps: 9000, lr: 3.0e-4}
batch_size: 8
val_every: 500
val_pairs: 300
half: true
out: runs/flownet2_tiny
