# A generic USB flight stick as SDL numbers its axes on most of them: 0 the stick's X
# (roll), 1 its Y (pitch), 2 the twist grip (rudder), 3 the throttle lever. Raw counts are
# SDL's -32768..32767; a stick pushed forward and a lever at its forward stop read negative.
# `tactile-hil joystick calibrate --out FILE` measures a device and writes its own file
# (docs/joystick.md describes every key).
name: generic
description: X/Y stick, twist rudder, throttle lever (first controller SDL lists)
device:
  guid: null   # SDL's 32-hex-digit GUID of the device; null: any
  name: null   # a part of SDL's name for it, case ignored; null: any
controls:
  aileron:
    axis: 0
    invert: false    # stick right reads positive
    dead_zone: 0.05  # fraction of the travel around the centre that reads 0
    expo: 0.2        # 0 linear .. 1 cubic: finer control near the centre
    min: -32768
    centre: 0
    max: 32767
  elevator:
    axis: 1
    invert: false    # stick back (towards the pilot) reads positive: nose up
    dead_zone: 0.05
    expo: 0.2
    min: -32768
    centre: 0
    max: 32767
  rudder:
    axis: 2
    invert: false    # twist right reads positive: right pedal
    dead_zone: 0.1   # a twist grip rests less precisely than a stick
    expo: 0.3
    min: -32768
    centre: 0
    max: 32767
  throttle:
    axis: 3
    invert: true     # the lever's forward stop reads -32768: full
    dead_zone: 0.02  # at the idle end
    min: -32768
    max: 32767
    idle: 0.0        # throttle at the lever's back stop
    full: 1.0        # throttle at its forward stop
