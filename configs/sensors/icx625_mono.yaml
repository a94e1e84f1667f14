# Sony ICX625ALA (interline CCD, 2/3", 5 MP), monochrome, as measured in the Point Grey
# Grasshopper3 GS3-PGE-50S5M-C, 12-bit ADC.
#
# Source: Point Grey (now Teledyne FLIR) EMVA 1288 data for the GS3-PGE-50S5M-C (its
# Grasshopper3 EMVA 1288 document, page 5), as tabulated beside Basler's piA2400-17gm data at
# https://mengineer.hatenablog.com/entry/2016/05/02/212822
#   quantum efficiency at 525 nm     57 %
#   temporal dark noise              8.28 e⁻
#   saturation capacity              5 903 e⁻
#   absolute sensitivity threshold   15.69 photons
#   maximum SNR                      37.71 dB   (check: 10·log10(5903) = 37.71 dB)
#   dynamic range                    9.41 bits  (check: log2(5903/8.28) = 9.48 bits)
# The same sensor in the Basler piA2400-17gm: 47 % at 545 nm, 13 e⁻, 7 000 e⁻ (other camera
# electronics and another operating point). Pixel pitch 3.45 µm and the 2448 × 2048 active
# array are Sony's.
#
# What the source does not give, and what we assumed instead:
# - K: not in the cited table. 0.68 DN/e⁻ puts the saturation capacity at 4014 DN of the
#   12-bit range, where a camera at 0 dB gain places it.
# - dark current: not in the cited table. 5 e⁻/s at 25 °C is an assumed value for an
#   uncooled interline CCD of this generation; doubling temperature 6.5 K (model default).
# - the QE curve's shape: only the 525 nm point is the datasheet's; the rest follows the
#   general shape of Sony's relative response for its 3.45 µm Super HAD CCDs (peak near
#   500 nm, falling faster into the red than a Pregius CMOS), scaled through that point.
# - the black level: 40 DN, so that dark frames do not clip at code 0 (EMVA 1288 asks for an
#   offset above the dark noise); the cited results do not say the camera's setting.
# - DSNU and PRNU: left at 0.
# - beyond 730 nm (not in the cited tables): silicon's near-infrared tail as in the generic mono
#   curve (1 − exp(−α·5 µm), α from Green & Keevers 1995; sensor/qe_curves.cpp), scaled to 0.17
#   at 730 nm; a table is zero beyond its last sample.
# - no IR-cut filter (ir_cut: 1): monochrome machine-vision cameras usually have a clear window.
sensor:
  model: "Sony ICX625ALA (simulated, GS3-PGE-50S5M-C)"
  resolution_px: [2448, 2048]
  pixel_pitch_um: 3.45
  cfa: mono
  qe:
    tabulated: [[380, 0.24], [400, 0.29], [450, 0.48], [500, 0.58], [525, 0.57], [550, 0.54],
                [600, 0.43], [650, 0.31], [700, 0.22], [730, 0.17], [760, 0.144], [800, 0.111],
                [850, 0.0757], [900, 0.0456], [950, 0.0243], [1000, 0.0101], [1050, 0.0026], [1100, 0.0006],
                [1150, 0.0]]
  read_noise_e: 8.28
  full_well_e: 5903
  system_gain_DN_per_e: 0.68
  adc_bits: 12
  dark_current_e_per_s: 5
  dark_reference_temperature_C: 25
  ir_cut: 1                # no IR-cut filter
  dsnu_e: 0
  prnu_percent: 0
  black_level_DN: 40        # assumed: an offset well above the dark noise, as EMVA 1288 measurements set it
