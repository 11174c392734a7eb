# CL-VO on human-motion data (helmet camera, every 6th frame): delta / zeta = 1 / 0.001, the paper's.
# Its pose units are not stated; on clvo's (metres, radians) that weight leaves rotation out of the
# loss, and on rendered walks zeta = 1 did better on validation (configs/reproduce/human.yaml):
# choose it on your own validation data.
model:
  name: clvo
  size: full
  height: 192
  width: 256
data:
  root: runs/walk
  train: ["00", "01", "02"]
  val: []
  val_from_train: 0.1
  test: ["03"]
loss:
  delta: 1.0
  zeta: 0.001
curriculum:
  preset: ga-cl
out: runs/clvo_human
