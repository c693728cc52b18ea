#include "caoa/capcm/capcm_options.h"

#include "caoa/util/check.h"
#include "caoa/util/enum_names.h"

namespace caoa {
namespace {

constexpr EnumName<CapcmDecoder> kDecoderNames[] = {
    {CapcmDecoder::kSeedUpsample, "seed-upsample"},
    {CapcmDecoder::kPcnGlobal, "pcn"},
};

}  // namespace

const char* CapcmDecoderName(CapcmDecoder decoder) {
  return EnumNameOr(kDecoderNames, decoder, "unknown");
}

CapcmDecoder ParseCapcmDecoder(const std::string& name) {
  return ParseEnum(kDecoderNames, name, "--decoder", "decoder");
}

void CapcmNetworkOptions::Check() const {
  const auto positive = [](int value, const char* name) {
    CAOA_CHECK_INPUT(value >= 1, name, "must be >= 1, got " << value);
  };
  positive(object_points, "object_points");
  CAOA_CHECK_INPUT(context_points >= 0, "context_points", "must be >= 0, got " << context_points);
  positive(point_feature_dim, "point_feature_dim");
  positive(num_centers, "num_centers");
  positive(neighbors, "neighbors");
  positive(local_feature_dim, "local_feature_dim");
  positive(center_feature_dim, "center_feature_dim");
  positive(global_feature_dim, "global_feature_dim");
  positive(regressed_seeds, "regressed_seeds");
  positive(decoder_hidden, "decoder_hidden");
  CAOA_CHECK_INPUT(upsample_factor >= 1 && upsample_factor <= 64, "upsample_factor",
                   "must be in [1, 64], got " << upsample_factor);
  CAOA_CHECK_INPUT(
      neighbors <= input_points(), "neighbors",
      "must not exceed the input points (" << input_points() << "), got " << neighbors);
}

CapcmNetworkOptions CapcmNetworkOptions::Tiny(bool use_context) {
  CapcmNetworkOptions options;
  options.object_points = 192;
  options.context_points = use_context ? 64 : 0;
  options.point_feature_dim = 16;
  options.num_centers = 32;
  options.neighbors = 8;
  options.local_feature_dim = 32;
  options.center_feature_dim = 32;
  options.global_feature_dim = 64;
  options.regressed_seeds = 32;
  options.upsample_factor = 4;
  options.decoder_hidden = 32;
  return options;
}

}  // namespace caoa
