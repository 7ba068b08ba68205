// Fuzz target: the checkpoint loader -- CheckpointStore::read_file (header, sizes, checksums)
// and the payload parsers behind it, RlsLearner::deserialize and OgpoeModel::deserialize (the
// model's wire format, model_serialization.hpp). Input: a checkpoint file's bytes; an input that
// does not start with the magic and whose first byte is odd is instead wrapped (after that byte)
// in a valid header, so that the payload parsers see arbitrary data past the file checks.
// Properties: no crash/UB; a rejected payload leaves the model exactly as it was (all-or-nothing);
// an accepted one serialises back to the same bytes.
#include <cstring>
#include <new>
#include <vector>

#include "fuzz_entry.hpp"
#include "fuzz_file.hpp"
#include "ogpoe/ogpoe_model.hpp"
#include "ogpoe/runtime/checkpoint.hpp"
#include "ogpoe/runtime/crc32.hpp"
#include "ogpoe/runtime/rls_learner.hpp"
#include "ogpoe/shapes/1x10x1x200.hpp"

namespace rt = ogpoe::runtime;

namespace {
using Model = ogpoe::OgpoeModel<1, 10, 1, 32, 200>;

template <typename L>
void check_all_or_nothing(L& model, const std::uint8_t* p, std::size_t n) {
  static std::vector<std::uint8_t> before, after;
  before.assign(model.serialized_size(), 0);
  OGPOE_FUZZ_CHECK(model.serialize(before.data(), before.size()) == before.size());
  const ogpoe::Status st = model.deserialize(p, n);
  after.assign(model.serialized_size(), 0);
  OGPOE_FUZZ_CHECK(model.serialize(after.data(), after.size()) == after.size());
  if (st != ogpoe::Status::Ok) {
    OGPOE_FUZZ_CHECK(after == before);  // rejected: unchanged
  } else {
    OGPOE_FUZZ_CHECK(after.size() == n && std::memcmp(after.data(), p, n) == 0);
  }
}

void check_payload(const std::uint8_t* p, std::size_t n) {
  static rt::RlsLearner<6, 3> rls;
  check_all_or_nothing(rls, p, n);
  static Model* model = [] {
    auto* m = new (std::nothrow) Model();
    if (m != nullptr) m->configure(Model::Config::paper());
    return m;
  }();
  if (model != nullptr) check_all_or_nothing(*model, p, n);
}
}  // namespace

OGPOE_FUZZ_TARGET(ogpoe_fuzz_checkpoint) {
  std::vector<std::uint8_t> file(data, data + size);
  const bool is_file = size >= 8 && std::memcmp(data, "OGPCKPT1", 8) == 0;
  if (!is_file && size > 0 && (data[0] & 1) != 0) {  // a valid header around arbitrary payload
    rt::CheckpointHeader h{};
    std::memcpy(h.magic, "OGPCKPT1", 8);
    h.format = 1;
    h.sequence = 7;
    h.payload_bytes = size - 1;
    h.payload_crc = rt::crc32(data + 1, size - 1);
    h.header_crc = rt::crc32(&h, offsetof(rt::CheckpointHeader, header_crc));
    file.assign(reinterpret_cast<const std::uint8_t*>(&h),
                reinterpret_cast<const std::uint8_t*>(&h) + sizeof h);
    file.insert(file.end(), data + 1, data + size);
  }
  const std::string path = ogpoe::fuzz::scratch_file("checkpoint", file.data(), file.size());
  if (path.empty()) return 0;
  rt::CheckpointHeader header{};
  std::vector<std::uint8_t> payload;
  std::string why;
  if (rt::CheckpointStore::read_file(path, header, payload, why)) {
    OGPOE_FUZZ_CHECK(payload.size() == header.payload_bytes);
    OGPOE_FUZZ_CHECK(file.size() == sizeof header + payload.size());
    check_payload(payload.data(), payload.size());
  } else {
    OGPOE_FUZZ_CHECK(!why.empty());
  }
  return 0;
}
