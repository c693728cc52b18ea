// The pictures drawn above capcm/ and dataset/: completion panels and grids
// (completion_pictures.h) and dataset sample montages (dataset_pictures.h).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "caoa/capcm/evaluate.h"
#include "caoa/capcm/model.h"
#include "caoa/dataset/storage.h"
#include "caoa/pipeline/completion_pictures.h"
#include "caoa/pipeline/dataset_pictures.h"
#include "caoa/render/color.h"
#include "caoa/render/image.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

// A scan-frame sample: a box on the floor, seen from +x (the object), its whole surface (the
// target) and floor points around it (the context).
CompletionSample MakeBoxSample(int index, const std::string& split) {
  Rng rng(DeriveSeed(3, "pictures-test-sample", index));
  CompletionSample sample;
  sample.kind = DatasetKind::kS2cCompletion;
  sample.sample_id = split + "_" + std::to_string(index);
  sample.scene_id = "scene_pictures";
  sample.split = split;
  const float size = static_cast<float>(rng.Uniform(0.4, 1.0));
  const Vector3f center(rng.Uniform(1, 3), rng.Uniform(1, 3), size);
  const auto surface_point = [&]() -> Vector3f {
    Vector3f p(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    p[rng.UniformInt(0, 2)] = rng.Bernoulli(0.5) ? 1.0f : -1.0f;
    return center + size * p;
  };
  for (int i = 0; i < 1500; ++i) sample.target.push_back(surface_point());
  while (sample.object.size() < 600) {
    const Vector3f p = surface_point();
    if (p.x() > center.x() + 0.5f * size) sample.object.push_back(p);
  }
  for (int i = 0; i < 1500; ++i) {
    sample.context.push_back(Vector3f(center.x() + rng.Uniform(-2, 2) * size,
                                      center.y() + rng.Uniform(-2, 2) * size, 0.0f));
  }
  return sample;
}

void WriteBoxDataset(const std::string& dir, int train, int test) {
  ShardWriterOptions options;
  options.dir = dir;
  options.name = "boxes";
  options.kind = DatasetKind::kS2cCompletion;
  DatasetShardWriter writer(options);
  for (int i = 0; i < train; ++i) writer.Add(MakeBoxSample(i, "train"));
  for (int i = 0; i < test; ++i) writer.Add(MakeBoxSample(100 + i, "test"));
  writer.Commit();
}

long long CountPixels(const Image& image, const Rgb& color) {
  long long count = 0;
  for (const Rgb& pixel : image.pixels()) count += pixel == color;
  return count;
}

TEST(CompletionPictures, ComparisonHasOneColumnPerModelAndOneRowPerSample) {
  ScopedTempDir data;
  WriteBoxDataset(data.path(), 2, 5);
  const DatasetReader reader = DatasetReader::Open(data.path(), "boxes");
  const CapcmModel with_context = CapcmModel::Create(CapcmNetworkOptions::Tiny(true), 1);
  const CapcmModel without_context = CapcmModel::Create(CapcmNetworkOptions::Tiny(false), 1);
  CompletionComparisonOptions options;
  options.num_samples = 3;
  const Image one = CompareCompletions({{"ctxt", &with_context}}, reader, options);
  const Image two =
      CompareCompletions({{"ctxt", &with_context}, {"normal", &without_context}}, reader, options);
  EXPECT_GT(two.width(), 1.8 * one.width());
  EXPECT_EQ(two.height(), one.height());
  options.num_samples = 1;
  EXPECT_LT(CompareCompletions({{"ctxt", &with_context}}, reader, options).height(), one.height());
  EXPECT_THROW(CompareCompletions({}, reader, options), InputError);
  EXPECT_THROW(CompareCompletions({{"null", nullptr}}, reader, options), Error);
  options.split = "validation";
  EXPECT_THROW(CompareCompletions({{"ctxt", &with_context}}, reader, options), InputError);
}

TEST(CompletionPictures, EvaluationPictureShowsThePicturedSamples) {
  ScopedTempDir data;
  WriteBoxDataset(data.path(), 0, 5);
  const DatasetReader reader = DatasetReader::Open(data.path(), "boxes");
  const CapcmModel model = CapcmModel::Create(CapcmNetworkOptions::Tiny(true), 2);
  CompletionEvalOptions options;
  options.num_pictures = 2;
  const CompletionEvalResult result = EvaluateCompletion(model, reader, options);
  ASSERT_EQ(result.pictured_samples.size(), 2u);
  const std::string png = data.File("completions.png");
  WriteEvaluatedCompletions(result, png);
  const Image image = ReadPng(png);
  // Two 320-pixel panels side by side, with the four colours of RenderCompletion.
  EXPECT_GE(image.width(), 2 * 320);
  EXPECT_LT(image.width(), 3 * 320);
  for (const Rgb& color : {colors::kBlack, colors::kLightGray, colors::kRed, colors::kGreen}) {
    EXPECT_GT(CountPixels(image, color), 100);
  }
  // No pictured sample: no picture, and nothing written.
  options.num_pictures = 0;
  const CompletionEvalResult numbers_only = EvaluateCompletion(model, reader, options);
  EXPECT_EQ(numbers_only.mean_cd_l1_x1000, result.mean_cd_l1_x1000);
  EXPECT_THROW(RenderEvaluatedCompletions(numbers_only), Error);
  WriteEvaluatedCompletions(numbers_only, data.File("none.png"));
  EXPECT_FALSE(FileExists(data.File("none.png")));
}

TEST(DatasetPictures, MontageShowsObjectContextAndTargetColours) {
  ScopedTempDir data;
  WriteBoxDataset(data.path(), 4, 4);
  ViewDatasetOptions view;
  view.dataset_dir = data.path();
  view.name = "boxes";
  view.out_png = data.File("view.png");
  view.count = 6;
  EXPECT_EQ(ViewDataset(view), 6);
  const Image image = ReadPng(view.out_png);
  EXPECT_GT(image.width(), 3 * view.viewer.width);
  EXPECT_GT(image.height(), 2 * view.viewer.height);
  EXPECT_GT(CountPixels(image, view.viewer.object_color), 1000);
  EXPECT_GT(CountPixels(image, view.viewer.target_color), 1000);
  EXPECT_GT(CountPixels(image, view.viewer.context_color), 1000);
  // Chosen ids instead of a spread; an unknown id is named.
  view.sample_ids = {"test_101", "train_0"};
  EXPECT_EQ(ViewDataset(view), 2);
  view.sample_ids = {"no_such_sample"};
  try {
    ViewDataset(view);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("no_such_sample"), std::string::npos) << error.what();
  }
  EXPECT_EQ(SampleCaption(MakeBoxSample(0, "train")), "train_0 ? (train)");
  EXPECT_THROW(RenderSample(CompletionSample{}), Error);
}

}  // namespace
}  // namespace caoa
