// The run's named random streams keep their seeds: stream_seed(seed, stream) is pinned to the
// values the streams had when each was a bare number (changing one would move every result).
#include "gairl/core/streams.h"

#include <gtest/gtest.h>

namespace gairl {
namespace {

TEST(Streams, NamedStreamsKeepTheirSeeds) {
  EXPECT_EQ(stream_seed(0, Stream::kBuiltinDemos), 7960286522194355700ULL);
  EXPECT_EQ(stream_seed(0, Stream::kHumanRewardNet), 487617019471545679ULL);
  EXPECT_EQ(stream_seed(0, Stream::kFeedbackSource), 17909611376780542444ULL);
  EXPECT_EQ(stream_seed(0, Stream::kGail), 1961750202426094747ULL);
  EXPECT_EQ(stream_seed(0, Stream::kBc), 6038094601263162090ULL);
  EXPECT_EQ(stream_seed(0, Stream::kEnvResets), 14232521865600346940ULL);
  EXPECT_EQ(stream_seed(0, Stream::kGairlAgent), 7313543279846440201ULL);
  EXPECT_EQ(stream_seed(0, Stream::kCGailAgent), 14038607207048404726ULL);
  EXPECT_EQ(stream_seed(0, Stream::kHAgent), 9665182471527586683ULL);
  EXPECT_EQ(stream_seed(7, Stream::kGail), 8346079845500723674ULL);
  EXPECT_EQ(stream_seed(7, Stream::kHAgent), 16934472341843718990ULL);
}

}  // namespace
}  // namespace gairl
