# Tiny CL-VO on `clvo synth --preset demo` data: about 25 minutes on two CPU cores (10 with model.freeze_flow=true).
# Frame strides and mirroring as in deepvo_demo.yaml: four short training streets are few
# enough to memorise otherwise.
model:
  name: clvo
  size: tiny
data:
  root: runs/synth-demo
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  val_from_train: 0.0
  test: ["06", "07"]  # seen only by clvo eval / clvo reproduce
  per_sequence: 100
  min_len: 5
  max_len: 10
  batch_size: 8
  augment:
    strides: [1, 2]
    mirror: 0.5
loss:
  zeta: 1000.0
lr_decay: 0.88
curriculum:
  preset: ga-cl
  max_epochs: 10
  patience: 10
# The cascade starts from the tiny FlowNet2-CSS prior pretrained on rendered flow
# (weights/flownet2css_tiny_synth.md says how it was made); flownet2_css= starts from scratch.
flownet2_css: weights/flownet2css_tiny_synth.pth.tar
out: runs/clvo_demo
