# The randomized-look fine-tune (flownet2_tiny_rand.yaml) with starts from rest added: plain driving's
# first 40 frames (the car accelerating from a stop), under the randomized look and the plain one, so
# that flow under 1.5 px at 64x192 is not a few per cent of the pairs.
#   the four randomized-look sets of flownet2_tiny_rand.yaml, and
#   clvo synth --preset flow-street --look randomized --seed 1500 --frames 40 --sequences 00-23 --out runs/synth-flow-slow-rand --workers 2
#   clvo synth --preset flow-street --seed 1600 --frames 40 --sequences 00-11 --out runs/synth-flow-slow --workers 2
#   clvo pretrain-flow --config configs/flownet2_tiny_rand_slow.yaml
size: tiny
init: weights/flownet2css_tiny_synth.pth.tar
sets:
  - root: runs/synth-flow-rand
    train: ["00", "01", "02", "03", "04", "05", "06"]
    val: ["07"]
  - root: runs/synth-flow-walk-rand
    train: ["00", "01", "02"]
    val: ["03"]
  - root: runs/synth-flow-street-rand
    train: ["00", "01", "02", "03", "04", "05", "06"]
    val: ["07"]
  - root: runs/synth-flow-corridor-rand
    train: ["00", "01", "02"]
    val: ["03"]
  - root: runs/synth-flow-slow-rand
    train: ["00", "01", "02", "03", "04", "05", "06", "07", "08", "09", "10", "11", "12", "13", "14", "15", "16", "17", "18", "19", "20", "21"]
    val: ["22", "23"]
  - root: runs/synth-flow-slow
    train: ["00", "01", "02", "03", "04", "05", "06", "07", "08", "09", "10"]
    val: ["11"]
stages:
  - {name: C, steps: 3000, lr: 1.0e-4}
  - {name: CS, steps: 1500, lr: 1.0e-4}
  - {name: CSS, steps: 2250, lr: 1.0e-4}
batch_size: 8
val_every: 500
val_pairs: 300
half: true
out: runs/flownet2_tiny_rand_slow
