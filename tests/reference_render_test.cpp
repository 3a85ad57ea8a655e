// Render.SmallSceneMatchesStoredReference: scenes/tests/reference-small.pbrt at 64 spp against
// its stored 4096-spp reference (command in the scene file). Metric: the error-to-noise ratio
// sum((x - ref)^2) / sum(var_x + var_ref) over all pixels and channels, 1 in expectation when the
// two differ only by noise (see ImageError). Seeds 1-5 gave 0.93-1.07; the bounds [0.8, 1.25]
// are about 4.5 of that spread away. A bias b in a pixel adds b^2 to the numerator: a bias of
// half a standard error in every pixel, or of 1.6 in a tenth of them, exceeds the upper bound.
// relMSE is reported alongside.
#include "device_fixture.h"
#include "render/image_io.h"
#include "render/image_metrics.h"
#include "render/renderer.h"

#include <gtest/gtest.h>

namespace kettle {

TEST(Render, SmallSceneMatchesStoredReference) {
    Scene scene = parseSceneFile(std::string(KETTLE_SCENES_DIR) + "/tests/reference-small.pbrt");
    Image ref = readImageRgb(std::string(KETTLE_TEST_DATA_DIR) + "/reference/reference-small.exr");
    ASSERT_EQ(ref.varianceRgb.size(), ref.rgb.size()) << "the reference must carry its variance";

    Renderer r(test::deviceContext(), scene);
    RenderOptions o;
    o.spp = scene.sampler.pixelSamples;
    o.seed = 1;
    RenderStats stats;
    Image img = r.render(o, stats);
    ImageError e = compareImages(img, ref);
    RecordProperty("relMSE", std::to_string(e.relMse));
    RecordProperty("errorToNoiseRatio", std::to_string(e.errorToNoiseRatio));
    EXPECT_LT(e.errorToNoiseRatio, 1.25) << "relMSE " << e.relMse;
    EXPECT_GT(e.errorToNoiseRatio, 0.8) << "suspiciously small: are the variances right?";
    EXPECT_LT(e.maxAbsErrorWithoutVariance, 1e-4);
}

}  // namespace kettle
