# Sony IMX174LLJ (Pregius, global shutter, 1/1.2"), monochrome, as measured in the
# Point Grey Grasshopper3 GS3-U3-23S6M-C at 0 dB gain, 12-bit ADC.
#
# Source: Point Grey (now Teledyne FLIR) EMVA 1288 results for the GS3-U3-23S6M, published in
# its "Camera Sensor Review" (https://www.ptgrey.com/camera-sensor-review) and its white paper
# "Sony Pregius Global Shutter CMOS Imaging Performance"; the figures below are as quoted at
# https://fhotolab.fherb.de/2016/09/07/sony-exmor-sensoren-dateblattrekonstruktion-imx157/
#   quantum efficiency at 525 nm     77 %
#   temporal dark noise              6.83 e⁻
#   saturation capacity              32 691 e⁻
#   gain                             0.51 e⁻/ADU on the 16-bit output scale
#   dynamic range                    73 dB      (check: 20·log10(32691/6.83) = 73.6 dB)
#   maximum SNR                      45.12 dB   (check: 10·log10(32691) = 45.14 dB)
# Pixel pitch 5.86 µm and the 1920 × 1200 active array are Sony's.
#
# What the source does not give, and what we assumed instead (change these if you have a
# measured value):
# - K: 0.51 e⁻/ADU at 16 bits is 1/(0.51·16) = 0.1225 DN/e⁻ at the camera's 12-bit ADC; the
#   saturation capacity then lands at 4005 DN, below the top code, as the datasheet's is.
# - dark current: not in the cited summary. 3 e⁻/s at 25 °C is an assumed, typical value for
#   a Pregius pixel; its doubling temperature (6.5 K) is the model default.
# - the QE curve's shape: only the 525 nm point is the datasheet's; the rest follows the
#   general shape of Sony's published relative response for the IMX174 (peak near 500–530 nm,
#   about half at 400 nm and 700 nm), scaled through that point. Beyond 730 nm (where Sony's
#   curve is not in the cited source) it follows silicon's near-infrared tail as the generic
#   mono curve does (1 − exp(−α·5 µm), α from Green & Keevers 1995; sensor/qe_curves.cpp),
#   scaled to 0.38 at 730 nm: a table is zero beyond its last sample.
# - the black level: 40 DN, so that dark frames do not clip at code 0 (EMVA 1288 asks for an
#   offset above the dark noise); the cited results do not say the camera's setting.
# - DSNU and PRNU: not in the cited summary; left at 0 (switch them on to study FPN).
# - no IR-cut filter (ir_cut: 1): monochrome machine-vision cameras usually have a clear window.
sensor:
  model: "Sony IMX174LLJ (simulated, GS3-U3-23S6M-C)"
  resolution_px: [1920, 1200]
  pixel_pitch_um: 5.86
  cfa: mono
  qe:
    tabulated: [[380, 0.33], [400, 0.42], [450, 0.65], [500, 0.76], [525, 0.77], [550, 0.75],
                [600, 0.66], [650, 0.55], [700, 0.44], [730, 0.38], [760, 0.322], [800, 0.249],
                [850, 0.169], [900, 0.102], [950, 0.054], [1000, 0.0227], [1050, 0.0058], [1100, 0.0013],
                [1150, 0.0]]
  read_noise_e: 6.83
  full_well_e: 32691
  system_gain_DN_per_e: 0.1225
  adc_bits: 12
  dark_current_e_per_s: 3
  dark_reference_temperature_C: 25
  ir_cut: 1                # no IR-cut filter
  dsnu_e: 0
  prnu_percent: 0
  black_level_DN: 40        # assumed: an offset well above the dark noise, as EMVA 1288 measurements set it
