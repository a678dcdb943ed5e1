#include "forestinv/segment_torch/range_model_file.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {
namespace {

constexpr const char* kMetaKey = "forestinv_meta";

torch::serialize::InputArchive OpenArchive(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a directory, not a model file");
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": model file not found");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error&) {
    // libtorch's messages are pages long; the user needs to know what the file is not.
    throw Error(path + ": not a forestinv range-image model (not a libtorch archive)");
  }
  return archive;
}

RangeModelMeta ReadMeta(torch::serialize::InputArchive& archive, const std::string& path) {
  c10::IValue value;
  if (!archive.try_read(kMetaKey, value) || !value.isString()) {
    throw Error(path + ": not a forestinv range-image model (no " + kMetaKey + " entry)");
  }
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(value.toStringRef());
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": model description is not JSON: " + e.what());
  }
  return MetaFromJson(json, path);
}

}  // namespace

RangeModelMeta ReadRangeModelMetaFile(const std::string& path) {
  torch::serialize::InputArchive archive = OpenArchive(path);
  return ReadMeta(archive, path);
}

void WriteFileViaRename(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    write(tmp);
  } catch (const c10::Error& e) {
    std::filesystem::remove(tmp);
    throw Error(path + ": cannot write: " + e.what_without_backtrace());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw Error(path + ": cannot write: " + ec.message());
  }
}

void SaveRangeModel(const std::string& path, RangeNet& net, const RangeModelMeta& meta) {
  WriteFileViaRename(path, [&](const std::string& tmp) {
    torch::serialize::OutputArchive archive;
    archive.write(kMetaKey, c10::IValue(MetaToJson(meta).dump()));
    net->save(archive);
    archive.save_to(tmp);
  });
}

void WriteInitialModelFile(const std::string& path, const RangeModelMeta& meta, uint64_t seed) {
  torch::manual_seed(seed);
  RangeNet net(meta.shape);
  SaveRangeModel(path, net, meta);
}

RangeNet LoadRangeModel(const std::string& path, RangeModelMeta* meta) {
  torch::serialize::InputArchive archive = OpenArchive(path);
  *meta = ReadMeta(archive, path);
  RangeNet net(meta->shape);
  try {
    net->load(archive);
  } catch (const c10::Error&) {
    throw Error(path + ": the model's weights do not match the network it describes");
  }
  net->eval();
  return net;
}

torch::Tensor NormalisedInput(const RangeImage& image, const RangeModelMeta& meta) {
  if (image.rows != meta.spec.rows || image.cols != meta.spec.cols) {
    throw Error("range image is " + std::to_string(image.rows) + " x " + std::to_string(image.cols) +
                ", the model needs " + meta.spec.Describe());
  }
  const int64_t pixels = static_cast<int64_t>(image.Pixels());
  torch::Tensor input = torch::empty({kRangeChannels, image.rows, image.cols}, torch::kFloat32);
  float* out = input.data_ptr<float>();
  const float* mask = image.channels.data() + kChannelMask * pixels;
  for (int c = 0; c < kRangeChannels; ++c) {
    const float* in = image.channels.data() + c * pixels;
    float* o = out + c * pixels;
    if (c == kChannelMask) {
      std::copy(in, in + pixels, o);
      continue;
    }
    const float mean = meta.mean[c], inv = 1.0f / meta.stddev[c];
    for (int64_t p = 0; p < pixels; ++p) o[p] = (in[p] - mean) * inv * mask[p];
  }
  return input;
}

}  // namespace forestinv::segment
