// Counter-based randomness: the irradiance image is bit-identical for any thread count and tile
// size order, with indirect light, MIS and textures in play.
#include <gtest/gtest.h>

#include "core/sampler.h"
#include "sim/default_config.h"
#include "test_util.h"

namespace camsim {

TEST(Determinism, SameImageForOneAndTwoThreads) {
  const test::Built b = test::build(defaultConfigYaml(), {{"sensor.resolution_px", "[80, 60]", "test"},
                                                          {"sensor.pixel_pitch_um", "27.6", "test"}});
  FrameJob job = b.job;
  job.sampling.spp = 4;
  RenderStats s1, s2;
  const IrradianceImage a = test::render(job, 1, &s1);
  const IrradianceImage c = test::render(job, 2, &s2);
  ASSERT_EQ(a.E.size(), c.E.size());
  EXPECT_TRUE(a.E == c.E);
  EXPECT_TRUE(a.variance == c.variance);
  EXPECT_TRUE(a.depth_m == c.depth_m);
  EXPECT_EQ(s1.rays.total(), s2.rays.total());
  EXPECT_GT(s1.rays.bounce, 0u) << "the default scene exercises indirect light";
}

TEST(Determinism, SeedChangesTheNoiseNotTheMean) {
  test::Built b = test::build(R"(
render: {spp: 64}
camera: {position_m: [0, -2, 1], look_at_m: [0, 0, 0]}
sensor: {resolution_px: [8, 8], pixel_pitch_um: 100}
materials: {m: {type: lambert, albedo: 0.5}}
objects: [{shape: rectangle, size_m: [10, 10], material: m}]
lights: [{type: rectangle, size_m: [1, 1], radiance_W_per_sr_m2: 10, transform: {rotate_deg: [180, 0, 0], translate_m: [0, 0, 2]}}]
)");
  FrameJob job = b.job;
  const IrradianceImage a = test::render(job);
  job.sampling.seed = 99;
  const IrradianceImage c = test::render(job);
  EXPECT_FALSE(a.E == c.E);
  double ma = 0, mc = 0;
  for (size_t p = 0; p < a.pixels(); ++p) {
    ma += a.E[p];
    mc += c.E[p];
  }
  EXPECT_NEAR(ma / mc, 1.0, 0.02);
}

}  // namespace camsim

namespace camsim {

TEST(Determinism, LaneParallelPhiloxMatchesRandom123) {
  // The renderer's vectorised Philox4x32-10 must reproduce Random123's stream exactly.
  uint32_t ctr[4][8], out[4][8];
  for (int l = 0; l < 8; ++l) {
    ctr[0][l] = 0x9000u + 77u * l;
    ctr[1][l] = l;
    ctr[2][l] = 12345u;
    ctr[3][l] = 0u;
  }
  philox4x32x10Lanes(ctr, 0xDEADBEEFu, 0x01234567u, out);
  for (int l = 0; l < 8; ++l) {
    r123::Philox4x32 p;
    const r123::Philox4x32::ctr_type c = {{ctr[0][l], ctr[1][l], ctr[2][l], ctr[3][l]}};
    const r123::Philox4x32::key_type k = {{0xDEADBEEFu, 0x01234567u}};
    const auto r = p(c, k);
    for (int w = 0; w < 4; ++w) EXPECT_EQ(out[w][l], r[w]) << "lane " << l << " word " << w;
  }
  // A sampler seeded with that block continues exactly like one that computed it.
  const uint32_t first[4] = {out[0][3], out[1][3], out[2][3], out[3][3]};
  Sampler a(0x01234567DEADBEEFull, ctr[0][3] | (uint64_t{ctr[1][3]} << 32), 12345u);
  Sampler b(0x01234567DEADBEEFull, ctr[0][3] | (uint64_t{ctr[1][3]} << 32), 12345u, first);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(a.nextU32(), b.nextU32());
}

}  // namespace camsim
