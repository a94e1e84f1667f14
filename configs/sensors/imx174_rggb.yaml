# Sony IMX174LQJ-C (Pregius, global shutter, 1/1.2"), the colour (Bayer) twin of
# imx174_mono.yaml, as in the Point Grey Grasshopper3 GS3-U3-23S6C-C at 0 dB gain, 12-bit ADC,
# with an IR-cut filter in front of the sensor.
#
# The colour die is the monochrome one with a colour filter array on top, so everything that is
# not spectral is taken from the monochrome camera's EMVA 1288 results (imx174_mono.yaml cites
# them): temporal dark noise 6.83 e⁻, saturation capacity 32 691 e⁻, 0.51 e⁻/ADU on the 16-bit
# scale (K = 0.1225 DN/e⁻ at 12 bits), pixel pitch 5.86 µm, 1920 × 1200 pixels.
#
# The QE curves follow the method Basler publishes for colour sensors, for which EMVA 1288 has
# no standard-compliant measurement ("About EMVA1288 Reports for Color Sensors",
# https://docs.baslerweb.com/knowledge/about-emva1288-reports-for-color-sensors): the colour
# camera's green QE at the monochrome measurement wavelength is the monochrome QE weighted by the
# IR-cut filter's transmittance, and the red and blue curves are scaled through it from the
# colour sensor's relative spectral response. Here:
#   qe.g(525 nm) = 0.77 (the monochrome camera's QE at 525 nm; the green filter's peak is taken
#                  as 1), and ir_cut(525 nm) = 0.93, so the green QE behind the filter is
#                  71.6 %. The 93 % is the IR-cut transmittance of Basler's worked example (at
#                  545 nm), assumed here for lack of Point Grey's filter curve.
#   qe.c(λ) = the monochrome curve of imx174_mono.yaml × a relative colour-filter transmittance.
#
# What the sources do not give, and what we assumed instead:
# - the colour filters' shape: typical pigment RGB filters (blue peak near 450–470 nm, green near
#   525–550 nm, red from 600 nm on, with the near-infrared leak that pigment filters have); the
#   IR-cut filter removes that leak.
# - the IR-cut filter: 93 % flat in the visible (as above), 50 % at 650 nm, closed by 690 nm.
# - the CFA phase: RGGB (the top-left pixel red); check PixelColorFilter on your camera.
# - dark current: as in imx174_mono.yaml, 3 e⁻/s at 25 °C (assumed, not in the cited summary).
# - the black level: 40 DN, so that dark frames do not clip at code 0 (EMVA 1288 asks for an
#   offset above the dark noise); the cited results do not say the camera's setting.
# - DSNU and PRNU: left at 0.
sensor:
  model: "Sony IMX174LQJ-C (simulated, GS3-U3-23S6C-C)"
  resolution_px: [1920, 1200]
  pixel_pitch_um: 5.86
  cfa: RGGB
  qe:
    r:
      tabulated: [[380, 0.010], [400, 0.013], [450, 0.019], [500, 0.023], [525, 0.031], [550, 0.038],
                  [575, 0.127], [590, 0.373], [600, 0.515], [625, 0.575], [650, 0.550], [700, 0.440],
                  [730, 0.380]]
    g:
      tabulated: [[380, 0.013], [400, 0.021], [450, 0.091], [475, 0.282], [500, 0.623], [525, 0.770],
                  [550, 0.720], [575, 0.508], [600, 0.238], [625, 0.073], [650, 0.028], [700, 0.044],
                  [730, 0.095]]
    b:
      tabulated: [[380, 0.182], [400, 0.336], [420, 0.471], [450, 0.650], [470, 0.659], [500, 0.471],
                  [525, 0.231], [550, 0.075], [575, 0.028], [600, 0.020], [650, 0.017], [700, 0.035],
                  [730, 0.076]]
  ir_cut:
    tabulated: [[380, 0.0], [390, 0.5], [410, 0.93], [630, 0.93], [650, 0.5], [670, 0.05], [690, 0.0],
                [730, 0.0]]
  read_noise_e: 6.83
  full_well_e: 32691
  system_gain_DN_per_e: 0.1225
  adc_bits: 12
  dark_current_e_per_s: 3
  dark_reference_temperature_C: 25
  dsnu_e: 0
  prnu_percent: 0
  black_level_DN: 40        # assumed: an offset well above the dark noise, as EMVA 1288 measurements set it
