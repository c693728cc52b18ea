#include "caoa/nn/distributed.h"

#include <torch/torch.h>
#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>

#include "caoa/util/check.h"
#include "caoa/util/logging.h"
#include "caoa/util/timer.h"

#ifndef USE_C10D_GLOO
#error "nn/distributed.cc needs USE_C10D_GLOO (set in src/caoa/nn/CMakeLists.txt)"
#endif

namespace caoa {
namespace {

std::chrono::milliseconds Milliseconds(double seconds) {
  return std::chrono::milliseconds(static_cast<int64_t>(seconds * 1000.0));
}

bool IsLoopback(const std::string& address) {
  return address == "localhost" || address.rfind("127.", 0) == 0 || address == "::1";
}

int ParseEnvInt(const char* name, const char* text) {
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text, &end, 10);
  CAOA_CHECK_INPUT(end != text && *end == '\0' && errno == 0 &&
                       value >= std::numeric_limits<int>::min() &&
                       value <= std::numeric_limits<int>::max(),
                   name, "not an integer: '" << text << "'");
  return static_cast<int>(value);
}

}  // namespace

void DistributedOptions::Check() const {
  CAOA_CHECK_INPUT(world_size >= 1, "--world-size", "must be >= 1, not " << world_size);
  CAOA_CHECK_INPUT(rank >= 0 && rank < world_size, "--rank",
                   "must be in [0, " << world_size << "), not " << rank);
  CAOA_CHECK_INPUT(master_port > 0 && master_port < 65536, "--master-port",
                   "must be in [1, 65535], not " << master_port);
  CAOA_CHECK_INPUT(!master_addr.empty() || !init_file.empty(), "--master-addr",
                   "is empty (and no --init-file)");
  CAOA_CHECK_INPUT(timeout_s > 0, "--dist-timeout", "must be > 0, not " << timeout_s);
  CAOA_CHECK_INPUT(bucket_bytes >= 1024, "bucket_bytes", "must be >= 1024, not " << bucket_bytes);
}

void ApplyLauncherEnvironment(DistributedOptions* options) {
  if (const char* v = std::getenv("RANK")) options->rank = ParseEnvInt("RANK", v);
  if (const char* v = std::getenv("WORLD_SIZE")) options->world_size = ParseEnvInt("WORLD_SIZE", v);
  if (const char* v = std::getenv("MASTER_ADDR")) options->master_addr = v;
  if (const char* v = std::getenv("MASTER_PORT")) {
    options->master_port = ParseEnvInt("MASTER_PORT", v);
  }
}

std::vector<BatchShard> ShardBatches(size_t num_samples, size_t batch_size, int rank,
                                     int world_size) {
  CAOA_CHECK_GT(batch_size, 0u);
  CAOA_CHECK(rank >= 0 && rank < world_size) << rank << " of " << world_size;
  std::vector<BatchShard> batches;
  const size_t w = static_cast<size_t>(world_size), r = static_cast<size_t>(rank);
  for (size_t begin = 0; begin < num_samples; begin += batch_size) {
    BatchShard b;
    b.begin = begin;
    b.end = std::min(num_samples, begin + batch_size);
    const size_t n = b.end - b.begin;
    b.local_begin = begin + n * r / w;
    b.local_end = begin + n * (r + 1) / w;
    batches.push_back(b);
  }
  return batches;
}

struct DataParallel::Group {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

namespace {

// Runs a collective; c10d's and Gloo's exceptions become caoa::Error naming the rank and the
// operation (a dead peer: "Connection closed by peer", a hung one: "Timed out").
template <typename F>
void Collective(const DistributedOptions& o, const char* what, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    throw Error(StrCat("distributed training, rank ", o.rank, " of ", o.world_size, ": ", what,
                       " failed (another rank died, hung past --dist-timeout ", o.timeout_s,
                       " s, or cannot be reached): ", e.what()));
  }
}

void Wait(c10d::ProcessGroup& group, std::vector<at::Tensor>& tensors, bool broadcast) {
  c10::intrusive_ptr<c10d::Work> work = broadcast
                                            ? group.broadcast(tensors, c10d::BroadcastOptions{})
                                            : group.allreduce(tensors, c10d::AllreduceOptions{});
  work->wait();
}

}  // namespace

DataParallel::DataParallel(const DistributedOptions& options) : options_(options) {
  options_.Check();
  if (!options_.enabled()) return;
  group_ = std::make_unique<Group>();
  const auto timeout = Milliseconds(options_.timeout_s);
  Collective(options_, "rendezvous", [&] {
    if (!options_.init_file.empty()) {
      group_->store = c10::make_intrusive<c10d::FileStore>(options_.init_file, options_.world_size);
      group_->store->setTimeout(timeout);
    } else {
      c10d::TCPStoreOptions store_options;
      store_options.port = static_cast<uint16_t>(options_.master_port);
      store_options.isServer = options_.rank == 0;
      store_options.numWorkers = options_.world_size;
      store_options.timeout = timeout;
      group_->store = c10::make_intrusive<c10d::TCPStore>(options_.master_addr, store_options);
    }
    auto gloo = c10d::ProcessGroupGloo::Options::create(timeout);
    // As PyTorch chooses Gloo's interface: GLOO_SOCKET_IFNAME, else the loopback for a local
    // master, else the address this host's name resolves to.
    if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME")) {
      gloo->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
    } else if (options_.init_file.empty() && IsLoopback(options_.master_addr)) {
      gloo->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    } else {
      gloo->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    }
    gloo->threads = 1;
    group_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(group_->store, options_.rank,
                                                                options_.world_size, gloo);
  });
  LOG(INFO) << "distributed training: rank " << options_.rank << " of " << options_.world_size
            << " joined (Gloo, "
            << (options_.init_file.empty()
                    ? StrCat("TCPStore ", options_.master_addr, ":", options_.master_port)
                    : StrCat("FileStore ", options_.init_file))
            << ")";
}

DataParallel::~DataParallel() = default;

std::vector<BatchShard> DataParallel::Batches(size_t num_samples, size_t batch_size) const {
  return ShardBatches(num_samples, batch_size, options_.rank, options_.world_size);
}

void DataParallel::BroadcastModule(torch::nn::Module& module) {
  if (!enabled()) return;
  torch::NoGradGuard no_grad;
  std::vector<at::Tensor> tensors;
  for (const at::Tensor& p : module.parameters()) tensors.push_back(p.detach());
  for (const at::Tensor& b : module.buffers()) tensors.push_back(b.detach());
  Collective(options_, "broadcast of the parameters", [&] {
    for (at::Tensor& t : tensors) {
      std::vector<at::Tensor> one = {t};
      Wait(*group_->group, one, /*broadcast=*/true);
    }
  });
}

void DataParallel::BroadcastBytes(std::string* bytes) {
  if (!enabled()) return;
  Collective(options_, "broadcast", [&] {
    std::vector<at::Tensor> size = {torch::tensor({static_cast<int64_t>(bytes->size())})};
    Wait(*group_->group, size, true);
    const int64_t n = size[0].item<int64_t>();
    std::vector<at::Tensor> data = {torch::empty({n}, torch::kUInt8)};
    if (is_main()) std::memcpy(data[0].data_ptr<uint8_t>(), bytes->data(), n);
    if (n > 0) Wait(*group_->group, data, true);
    bytes->assign(reinterpret_cast<const char*>(data[0].data_ptr<uint8_t>()), n);
  });
}

void DataParallel::BroadcastTrainingState(torch::nn::Module& module,
                                          torch::optim::Optimizer& optimizer) {
  if (!enabled()) return;
  std::string bytes;
  if (is_main()) {
    torch::serialize::OutputArchive archive, model, state;
    module.save(model);
    optimizer.save(state);
    archive.write("model", model);
    archive.write("optimizer", state);
    std::ostringstream out;
    archive.save_to(out);
    bytes = out.str();
  }
  BroadcastBytes(&bytes);
  if (is_main()) return;
  std::istringstream in(bytes);
  torch::serialize::InputArchive archive, model, state;
  archive.load_from(in);
  archive.read("model", model);
  archive.read("optimizer", state);
  module.load(model);
  optimizer.load(state);
}

void DataParallel::AverageGradients(torch::nn::Module& module, size_t local_count,
                                    size_t global_count) {
  if (!enabled()) return;
  CAOA_CHECK(global_count > 0 && local_count <= global_count)
      << local_count << " of " << global_count;
  const Timer timer;
  torch::NoGradGuard no_grad;
  const double scale = static_cast<double>(local_count) / static_cast<double>(global_count);
  std::vector<at::Tensor> params;
  for (const at::Tensor& p : module.parameters()) {
    if (p.requires_grad()) params.push_back(p);
  }
  // Buckets of consecutive parameters of one dtype, at most bucket_bytes each (a larger tensor
  // alone).
  size_t first = 0;
  while (first < params.size()) {
    size_t last = first;
    int64_t bytes = 0;
    while (last < params.size() && params[last].scalar_type() == params[first].scalar_type() &&
           (last == first ||
            bytes + params[last].numel() * params[last].element_size() <= options_.bucket_bytes)) {
      bytes += params[last].numel() * params[last].element_size();
      ++last;
    }
    std::vector<at::Tensor> pieces;
    for (size_t i = first; i < last; ++i) {
      const at::Tensor& g = params[i].grad();
      pieces.push_back(g.defined() ? g.reshape({-1})
                                   : torch::zeros({params[i].numel()}, params[i].options()));
    }
    std::vector<at::Tensor> flat = {torch::cat(pieces).mul_(scale)};
    Collective(options_, "gradient all-reduce", [&] { Wait(*group_->group, flat, false); });
    int64_t offset = 0;
    for (size_t i = first; i < last; ++i) {
      at::Tensor& p = params[i];
      const int64_t n = p.numel();
      const at::Tensor reduced = flat[0].narrow(0, offset, n).view(p.sizes());
      if (p.grad().defined()) {
        p.mutable_grad().copy_(reduced);
      } else {
        p.mutable_grad() = reduced.clone();
      }
      offset += n;
    }
    ++stats_.buckets;
    stats_.bytes_reduced += bytes;
    first = last;
  }
  ++stats_.gradient_reductions;
  stats_.seconds += timer.ElapsedSeconds();
}

std::vector<double> DataParallel::Sum(std::vector<double> values) {
  if (!enabled() || values.empty()) return values;
  std::vector<at::Tensor> t = {torch::tensor(values, torch::kFloat64)};
  Collective(options_, "all-reduce", [&] { Wait(*group_->group, t, false); });
  for (size_t i = 0; i < values.size(); ++i) values[i] = t[0][i].item<double>();
  return values;
}

double DataParallel::GlobalMean(double local_sum, double local_count) {
  const std::vector<double> sums = Sum({local_sum, local_count});
  return sums[1] > 0 ? sums[0] / sums[1] : std::numeric_limits<double>::quiet_NaN();
}

void DataParallel::Barrier() {
  if (!enabled()) return;
  Collective(options_, "barrier", [&] { group_->group->barrier()->wait(); });
}

}  // namespace caoa
