#include "smc/sim/controller_tape.hpp"

#include <bit>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

namespace smc::sim {

namespace {
constexpr char kMagic[8] = {'S', 'M', 'C', 'T', 'A', 'P', 'E', '1'};
constexpr std::size_t kLawBytes = 24;

template <class T>
void put(std::ofstream& f, const T& v) {
  f.write(reinterpret_cast<const char*>(&v), sizeof v);  // little-endian hosts only (static_assert below)
}
template <class T>
T get(std::ifstream& f) {
  T v{};
  f.read(reinterpret_cast<char*>(&v), sizeof v);
  return v;
}
static_assert(std::endian::native == std::endian::little, "the tape is little-endian, as the Cortex-M3");
}  // namespace

std::shared_ptr<ControllerTape> state_tape(std::string law, std::vector<std::string> x, std::vector<std::string> u) {
  auto tp = std::make_shared<ControllerTape>();
  tp->law = std::move(law);
  tp->inputs = {"t"};
  for (auto& n : x) tp->inputs.push_back(std::move(n));
  const std::size_t nu = u.size();
  for (auto& n : u) tp->outputs.push_back(std::move(n));
  for (std::size_t k = 0; k < nu; ++k) tp->outputs.push_back(nu == 1 ? "sigma" : "sigma" + std::to_string(k + 1));
  return tp;
}

void ControllerTape::push(const double* in, const double* out) {
  data.insert(data.end(), in, in + inputs.size());
  data.insert(data.end(), out, out + outputs.size());
}

void write_controller_tape(const std::filesystem::path& file, const ControllerTape& tape) {
  if (tape.law.size() >= kLawBytes) throw std::runtime_error("controller tape: law name too long: " + tape.law);
  std::string names;
  for (const auto& v : {tape.inputs, tape.outputs})
    for (const auto& n : v) names += n + '\0';
  while (names.size() % 8) names += '\0';
  std::ofstream f(file, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error(fmt::format("cannot open {} for writing", file.string()));
  f.write(kMagic, 8);
  char law[kLawBytes] = {};
  std::memcpy(law, tape.law.data(), tape.law.size());
  f.write(law, kLawBytes);
  put(f, static_cast<std::uint32_t>(tape.inputs.size()));
  put(f, static_cast<std::uint32_t>(tape.outputs.size()));
  put(f, static_cast<std::uint64_t>(tape.count()));
  put(f, static_cast<std::uint32_t>(names.size()));
  put(f, std::uint32_t{0});
  f.write(names.data(), static_cast<std::streamsize>(names.size()));
  f.write(reinterpret_cast<const char*>(tape.data.data()),
          static_cast<std::streamsize>(tape.count() * tape.width() * sizeof(double)));
  f.flush();
  if (!f) throw std::runtime_error(fmt::format("writing {} failed", file.string()));
}

ControllerTape read_controller_tape(const std::filesystem::path& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw std::runtime_error(fmt::format("cannot open {}", file.string()));
  char magic[8];
  f.read(magic, 8);
  if (!f || std::memcmp(magic, kMagic, 8) != 0)
    throw std::runtime_error(fmt::format("{}: not a controller tape (no SMCTAPE1 header)", file.string()));
  char law[kLawBytes];
  f.read(law, kLawBytes);
  ControllerTape t;
  t.law.assign(law, strnlen(law, kLawBytes));
  const auto n_in = get<std::uint32_t>(f), n_out = get<std::uint32_t>(f);
  const auto count = get<std::uint64_t>(f);
  const auto names_bytes = get<std::uint32_t>(f);
  get<std::uint32_t>(f);
  if (!f || n_in + n_out == 0 || n_in + n_out > 4096 || names_bytes > (1u << 20))
    throw std::runtime_error(fmt::format("{}: corrupt tape header", file.string()));
  std::string names(names_bytes, '\0');
  f.read(names.data(), names_bytes);
  std::size_t pos = 0;
  for (std::uint32_t k = 0; k < n_in + n_out; ++k) {
    const std::size_t end = names.find('\0', pos);
    if (end == std::string::npos) throw std::runtime_error(fmt::format("{}: corrupt column names", file.string()));
    (k < n_in ? t.inputs : t.outputs).push_back(names.substr(pos, end - pos));
    pos = end + 1;
  }
  t.data.resize(count * (n_in + n_out));
  f.read(reinterpret_cast<char*>(t.data.data()), static_cast<std::streamsize>(t.data.size() * sizeof(double)));
  if (!f) throw std::runtime_error(fmt::format("{}: truncated: {} records announced", file.string(), count));
  return t;
}

}  // namespace smc::sim
