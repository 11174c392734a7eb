# Tiny CL-VO on rendered helmet-camera walks (configs/reproduce/human.yaml), every 6th frame of
# 30 Hz as the paper's human-motion experiment. The paper's loss weights for its walks are
# delta / zeta = 1 / 0.001; on clvo's pose vectors (metres, radians) that leaves rotation out of the
# loss, so zeta = 1 here, chosen on the validation walk 05 among 0.001, 1, 10 and 100
# (benchmarks/human_zeta_validation.py; the plan's choices block has the numbers).
model:
  name: clvo
  size: tiny
  height: 64
  width: 128
data:
  root: runs/human/data
  train: ["00", "01", "02", "03", "04"]
  val: ["05"]
  val_from_train: 0.0
  test: ["06", "07"]  # seen only by clvo eval / clvo reproduce
  per_sequence: 40
  min_len: 5
  max_len: 10
  batch_size: 8
  augment:
    strides: [1, 2]
    mirror: 0.5
loss:
  delta: 1.0
  zeta: 1.0  # the paper: 0.001
lr_decay: 0.88
curriculum:
  preset: ga-cl
  max_epochs: 10
  patience: 10
flownet2_css: weights/flownet2css_tiny_synth.pth.tar
out: runs/clvo_human_tiny
