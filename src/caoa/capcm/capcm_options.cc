#include "caoa/capcm/capcm_options.h"

#include <cstdlib>

#include "caoa/util/check.h"
#include "caoa/util/enum_names.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

constexpr EnumName<CapcmDecoder> kDecoderNames[] = {
    {CapcmDecoder::kSeedUpsample, "seed-upsample"},
    {CapcmDecoder::kPcnGlobal, "pcn"},
};

constexpr EnumName<CapcmArchitecture> kArchitectureNames[] = {
    {CapcmArchitecture::kStandIn, "standin"},
    {CapcmArchitecture::kOdgnet, "odgnet"},
};

}  // namespace

const char* CapcmArchitectureName(CapcmArchitecture architecture) {
  return EnumNameOr(kArchitectureNames, architecture, "unknown");
}

CapcmArchitecture ParseCapcmArchitecture(const std::string& name) {
  return ParseEnum(kArchitectureNames, name, "--architecture", "architecture");
}

int OdgnetOptions::output_points() const {
  int count = num_seeds;
  for (const int factor : up_factors) count *= factor;
  return count;
}

OdgnetOptions OdgnetOptions::Paper() {
  OdgnetOptions o;
  o.num_seeds = 1024;
  o.seed_feature_dim = 128;
  o.global_feature_dim = 512;
  o.decoder_dim = 256;
  o.num_dictionaries = 256;
  o.encoder_neighbors = 16;
  o.attention_dim = 64;
  o.attention_hidden_multiplier = 4;
  o.up_neighbors = 20;
  o.up_query_dim = 128;
  o.up_factors = {1, 4, 4};
  return o;
}

OdgnetOptions OdgnetOptions::Tiny() {
  OdgnetOptions o;
  o.num_seeds = 32;
  o.seed_feature_dim = 16;
  o.global_feature_dim = 32;
  o.decoder_dim = 16;
  o.num_dictionaries = 8;
  o.encoder_neighbors = 4;
  o.attention_dim = 8;
  o.attention_hidden_multiplier = 1;
  o.up_neighbors = 4;
  o.up_query_dim = 8;
  o.up_factors = {1, 2};
  return o;
}

void OdgnetOptions::Check() const {
  const auto positive = [](int value, const char* name) {
    CAOA_CHECK_INPUT(value >= 1, name, "must be >= 1, got " << value);
  };
  CAOA_CHECK_INPUT(num_seeds >= 16 && num_seeds % 16 == 0, "odgnet num_seeds",
                   "must be a positive multiple of 16, got " << num_seeds);
  positive(seed_feature_dim, "odgnet seed_feature_dim");
  positive(global_feature_dim, "odgnet global_feature_dim");
  positive(decoder_dim, "odgnet decoder_dim");
  CAOA_CHECK_INPUT(
      num_dictionaries >= 2, "odgnet num_dictionaries",
      "must be >= 2 (the second dictionary has half as many atoms), got " << num_dictionaries);
  CAOA_CHECK_INPUT(
      encoder_neighbors >= 1 && encoder_neighbors <= num_seeds / 8, "odgnet encoder_neighbors",
      "must be in [1, num_seeds / 8 = " << num_seeds / 8 << "], got " << encoder_neighbors);
  positive(attention_dim, "odgnet attention_dim");
  positive(attention_hidden_multiplier, "odgnet attention_hidden_multiplier");
  CAOA_CHECK_INPUT(up_neighbors >= 1 && up_neighbors <= num_seeds, "odgnet up_neighbors",
                   "must be in [1, num_seeds = " << num_seeds << "], got " << up_neighbors);
  positive(up_query_dim, "odgnet up_query_dim");
  CAOA_CHECK_INPUT(!up_factors.empty() && up_factors.size() <= 4, "odgnet up_factors",
                   "need 1 to 4 upsampling stages, got " << up_factors.size());
  for (const int factor : up_factors) {
    CAOA_CHECK_INPUT(factor >= 1 && factor <= 16, "odgnet up_factors",
                     "every factor must be in [1, 16], got " << factor);
  }
}

OdgnetOptions OdgnetOptionsNamed(const std::string& name) {
  if (name == "compact") return OdgnetOptions::Compact();
  if (name == "paper") return OdgnetOptions::Paper();
  CAOA_CHECK_INPUT(false, "--odgnet-size", "must be compact or paper, got '" << name << "'");
  return {};
}

std::string FormatUpFactors(const std::vector<int>& factors) {
  std::string text;
  for (size_t i = 0; i < factors.size(); ++i) text += (i ? "," : "") + std::to_string(factors[i]);
  return text;
}

std::vector<int> ParseUpFactors(const std::string& text) {
  std::vector<int> factors;
  for (const std::string& part : Split(text, ',')) {
    const std::string item = Trim(part);
    char* end = nullptr;
    const long value = std::strtol(item.c_str(), &end, 10);
    CAOA_CHECK_INPUT(!item.empty() && end != nullptr && *end == '\0', "odgnet up_factors",
                     "not a comma-separated list of integers: '" << text << "'");
    factors.push_back(static_cast<int>(value));
  }
  return factors;
}

int CapcmNetworkOptions::coarse_points() const {
  return architecture == CapcmArchitecture::kOdgnet ? odgnet.num_seeds
                                                    : regressed_seeds + num_centers;
}

int CapcmNetworkOptions::output_points() const {
  return architecture == CapcmArchitecture::kOdgnet ? odgnet.output_points()
                                                    : coarse_points() * upsample_factor;
}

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
  if (architecture == CapcmArchitecture::kOdgnet) {
    odgnet.Check();
    CAOA_CHECK_INPUT(odgnet.encoder_neighbors <= input_points(), "odgnet encoder_neighbors",
                     "must not exceed the input points (" << input_points() << ")");
  }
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

CapcmNetworkOptions CapcmNetworkOptions::TinyOdgnet(bool use_context) {
  CapcmNetworkOptions options = Tiny(use_context);
  options.architecture = CapcmArchitecture::kOdgnet;
  options.odgnet = OdgnetOptions::Tiny();
  return options;
}

}  // namespace caoa
