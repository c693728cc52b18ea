#include "caoa/testing/tiny_models.h"

#include <map>

#include "caoa/align/ocam.h"
#include "caoa/align/point_prep.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/sem.h"
#include "caoa/capcm/train.h"
#include "caoa/dataset/storage.h"
#include "caoa/io/cad_library.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"

namespace caoa {

void TinyModelOptions::Check() const {
  CAOA_CHECK_INPUT(DirectoryExists(dataset_dir), dataset_dir, "dataset folder not found");
  CAOA_CHECK_INPUT(DirectoryExists(library), library, "CAD library not found");
  CAOA_CHECK_INPUT(!out_dir.empty(), "out_dir", "required");
  CAOA_CHECK_INPUT(epochs >= 1, "epochs", "must be >= 1");
}

namespace {

TrainLoopOptions TinyLoop(const TinyModelOptions& options, int batch_size) {
  TrainLoopOptions loop;
  loop.epochs = options.epochs;
  loop.batch_size = batch_size;
  loop.learning_rate = 1e-3;
  loop.seed = options.seed;
  loop.num_threads = options.num_threads;
  loop.resume = false;
  return loop;
}

}  // namespace

void TrainTinyModels(const TinyModelOptions& options) {
  options.Check();
  CreateDirectories(options.out_dir);
  for (const bool context : {true, false}) {
    CapcmTrainOptions capcm;
    capcm.dataset_dir = options.dataset_dir;
    capcm.dataset_name = options.dataset_name;
    capcm.val_split = "";
    capcm.out_dir = JoinPaths(options.out_dir, context ? "capcm_run" : "capcm_no_context_run");
    capcm.network = CapcmNetworkOptions::Tiny(context);
    capcm.epochs = options.epochs;
    capcm.batch_size = 4;
    capcm.target_points = 256;
    capcm.learning_rate = 2e-3;
    capcm.seed = options.seed;
    capcm.threads = options.num_threads;
    const CapcmTrainResult result = TrainCapcm(capcm);
    WriteFileAtomic(JoinPaths(options.out_dir, context ? "capcm.pt" : "capcm_no_context.pt"),
                    ReadFileToString(result.weights_path));
  }

  std::vector<CadModel> library;
  std::map<std::string, size_t> by_key;
  for (const CadLibraryEntry& entry : ListCadLibrary(options.library)) {
    CadModel model = LoadCadModel(entry);
    model.category = entry.category;
    model.symmetry = entry.symmetry;
    by_key[model.Key()] = library.size();
    library.push_back(std::move(model));
  }
  const DatasetReader reader = DatasetReader::Open(options.dataset_dir, options.dataset_name);
  std::vector<CompletionSample> samples;
  for (size_t i = 0; i < reader.size(); ++i) {
    const SampleEntry& entry = reader.entry(i);
    if (by_key.count(entry.catid_cad + "_" + entry.id_cad)) samples.push_back(reader.Read(i));
  }
  CAOA_CHECK_INPUT(!samples.empty(), options.dataset_dir, "no sample with a library model");

  SemTrainOptions sem;
  sem.model = SemOptions::Tiny();
  sem.loop = TinyLoop(options, 8);
  const SymmetryEncoder encoder =
      TrainSem(MakeSemExamples(library, sem.model.num_points, 7), {}, sem).encoder;
  encoder.Save(JoinPaths(options.out_dir, "sem.pt"));

  RetrievalTrainOptions retrieval;
  retrieval.model.num_points = 256;
  retrieval.model.embedding_dim = 32;
  retrieval.model.widths = {32, 64};
  retrieval.loop = TinyLoop(options, 8);
  std::vector<RetrievalExample> retrieval_examples;
  for (const CompletionSample& s : samples) {
    const CadModel& model = library[by_key.at(s.catid_cad + "_" + s.id_cad)];
    retrieval_examples.push_back({s.target, model.Key(), model.category});
  }
  TrainRetrieval(retrieval_examples, {}, MakeRetrievalLibrary(library, 512, 7), retrieval)
      .net.Save(JoinPaths(options.out_dir, "retrieval.pt"));

  const EmbeddingCache vectors = BuildSemEmbeddingCache(encoder, library, "", 7);
  struct Variant {
    const char* file;
    bool completion, sem;
  };
  for (const Variant& variant : {Variant{"ocam.pt", true, true}, Variant{"ocam_no_sem.pt", true, false},
                                 Variant{"ocam_no_completion_no_sem.pt", false, false}}) {
    OcamTrainOptions ocam;
    ocam.model.grid_resolution = 16;
    ocam.model.base_channels = 4;
    ocam.model.feature_dim = 32;
    ocam.model.head_hidden = 32;
    ocam.model.sem_dim = encoder.options().embedding_dim;
    ocam.model.use_sem = variant.sem;
    ocam.model.chamfer_points = 64;
    ocam.loop = TinyLoop(options, 4);
    std::vector<OcamExample> examples;
    for (const CompletionSample& s : samples) {
      const std::string key = s.catid_cad + "_" + s.id_cad;
      const CadModel& model = library[by_key.at(key)];
      std::vector<float> embedding = variant.sem ? *vectors.Find(key) : std::vector<float>();
      examples.push_back(MakeOcamExample(
          s, SampleMeshPoints(model.mesh, 512, DeriveSeed(7, key)), std::move(embedding),
          variant.completion));
    }
    TrainOcam(examples, {}, ocam).net.Save(JoinPaths(options.out_dir, variant.file));
  }
}

}  // namespace caoa
