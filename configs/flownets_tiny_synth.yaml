# Tiny FlowNet2-S (DeepVO's encoder at size tiny) pretrained on the pairs of the tiny FlowNet2-CSS
# prior (configs/flownet2_tiny_synth.yaml: the same four rendered sets, the same split), with the
# first stage's budget and learning rate of that prior's schedule: DeepVO started from flow
# pretraining like for like with CL-VO's cascade (Wang et al. start DeepVO from FlowNetS).
#   the four clvo synth commands of configs/flownet2_tiny_synth.yaml, then
#   clvo pretrain-flow --config configs/flownets_tiny_synth.yaml
network: s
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
  - {name: S, steps: 12000, lr: 3.0e-4}
batch_size: 8
val_every: 500
val_pairs: 300
half: true
out: runs/flownets_tiny
