// Options of the CAPCM completion network (torch-free, so that every caller can include it).
#pragma once

#include <string>
#include <vector>

namespace caoa {

// Which network CAPCM is.
enum class CapcmArchitecture {
  // The compact stand-in: one EdgeConv layer, seeds and one x`upsample_factor` stage (the fields
  // of CapcmNetworkOptions below).
  kStandIn,
  // ODGNet (Cai et al., AAAI 2024): a point-transformer encoder, seed generation refined by
  // orthogonal dictionaries, input centres merged with the seeds, a multi-stage upsampler
  // (CapcmNetworkOptions::odgnet).
  kOdgnet,
};
const char* CapcmArchitectureName(CapcmArchitecture architecture);  // "standin", "odgnet"
CapcmArchitecture ParseCapcmArchitecture(const std::string& name);  // Throws InputError.

// ODGNet's widths and depths. Defaults are the `compact` configuration (trains on 2 CPU cores,
// 2,048 output points); Paper() is the published PCN configuration (16,384 output points).
struct OdgnetOptions {
  // Coarse points: num_seeds / 2 farthest-point centres of the object (the first set
  // abstraction, merged into the output) + num_seeds / 2 generated seeds. Multiple of 16.
  int num_seeds = 256;           // Paper: 1024.
  int seed_feature_dim = 64;     // Per-seed feature (first set abstraction); paper 128.
  int global_feature_dim = 256;  // Shape code of the last set abstraction; paper 512.
  int decoder_dim = 128;         // Second set abstraction and seed generator width; paper 256.
  int num_dictionaries = 64;     // Atoms of the first dictionary (the second has half); 256.
  int encoder_neighbors = 16;    // k of the set abstractions and transformers; paper 16.
  int attention_dim = 32;        // Vector-attention width (all transformers); paper 64.
  int attention_hidden_multiplier = 2;   // Hidden width of the attention MLPs; paper 4.
  int up_neighbors = 8;                  // k of the upsampling transformers; paper 20.
  int up_query_dim = 32;                 // Width of the upsampler's point MLP; paper 128.
  std::vector<int> up_factors = {2, 4};  // Per upsampling stage; paper {1, 4, 4}.

  int output_points() const;
  static OdgnetOptions Compact() { return OdgnetOptions(); }
  static OdgnetOptions Paper();
  // Seconds-long tests: 32 seeds, 64 output points.
  static OdgnetOptions Tiny();
  void Check() const;  // Throws InputError naming the offending option.
};
// "compact" or "paper"; throws InputError.
OdgnetOptions OdgnetOptionsNamed(const std::string& name);
// "2,4" <-> {2, 4}; parsing throws InputError.
std::string FormatUpFactors(const std::vector<int>& factors);
std::vector<int> ParseUpFactors(const std::string& text);

enum class CapcmDecoder {
  // ODGNet-like: coarse seeds regressed from the global feature merged with farthest-point
  // samples of the input object, then an offset-predicting x`upsample_factor` refinement that
  // reads each seed's local encoder feature.
  kSeedUpsample,
  // PCN-like baseline: all coarse points regressed from the global feature, then folding-style
  // upsampling from the global feature alone.
  kPcnGlobal,
};
const char* CapcmDecoderName(CapcmDecoder decoder);       // "seed-upsample", "pcn"
CapcmDecoder ParseCapcmDecoder(const std::string& name);  // Throws InputError.

struct CapcmNetworkOptions {
  CapcmArchitecture architecture = CapcmArchitecture::kStandIn;
  OdgnetOptions odgnet;  // kOdgnet only.
  // The stand-in's options (decoder .. decoder_hidden); object_points and context_points are
  // shared by both architectures.
  CapcmDecoder decoder = CapcmDecoder::kSeedUpsample;
  // Input rows: object_points rows (flag +1) then context_points rows (flag -1). 1024 + 1024 is
  // the 2,048-point context-aware input; context_points = 0 is the paper's normal setting
  // (object points only).
  int object_points = 1024;
  int context_points = 1024;
  int point_feature_dim = 64;    // Per-point shared MLP (4 -> 32 -> point_feature_dim).
  int num_centers = 256;         // Farthest-point centres on the object for local features.
  int neighbors = 16;            // k of the EdgeConv-style grouping (object and context points).
  int local_feature_dim = 128;   // Width of the edge function.
  int center_feature_dim = 256;  // Per-centre feature after the local grouping.
  int global_feature_dim = 512;
  int regressed_seeds = 256;  // Coarse points regressed from the global feature.
  // kSeedUpsample: the num_centers object centres join the coarse set (so coarse =
  // regressed_seeds + num_centers); kPcnGlobal regresses all of them instead.
  int upsample_factor = 4;   // Fine points per coarse point.
  int decoder_hidden = 128;  // Width of the upsampling MLP.

  bool use_context() const { return context_points > 0; }
  int input_points() const { return object_points + context_points; }
  int coarse_points() const;
  int output_points() const;  // 2048 for the stand-in and the compact ODGNet.
  void Check() const;         // Throws InputError naming the offending option.
  // A network small enough to train in a second on one core (tests and smoke runs): 192 object +
  // 64 context points (none without context), 32 centres, 256 output points.
  static CapcmNetworkOptions Tiny(bool use_context = true);
  // The same input sizes with a tiny ODGNet (OdgnetOptions::Tiny()).
  static CapcmNetworkOptions TinyOdgnet(bool use_context = true);
};

}  // namespace caoa
