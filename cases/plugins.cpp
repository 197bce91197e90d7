// Plug-ins: a user's systems compiled into a shared object against the
// installed smc (smc_add_system, cmake/smcPlugin.cmake) and loaded at run
// time by `smc --plugin FILE`, SMC_PLUGIN_PATH or smc.load_plugin in Python.
// dlopen runs the plug-in's SMC_REGISTER_SYSTEM registrars, which only record
// a function pointer; its systems are made (the SystemDef built) only after
// its smc_plugin_info() matched this build's, so a plug-in of another smc is
// refused before any of its systems is made (its static initialisers, the
// registrars among them, do run inside dlopen).
#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "registry.hpp"

namespace smc::cases {

namespace fs = std::filesystem;

namespace {
std::vector<LoadedPlugin>& plugins() {
  static std::vector<LoadedPlugin> p;
  return p;
}
/// Files refused before, with the reason (loading one again repeats it: its
/// handle stays open, so its registrars would not run a second time).
std::vector<std::pair<std::string, std::string>>& refused() {
  static std::vector<std::pair<std::string, std::string>> r;
  return r;
}
/// Clears the registry's "loading" mark when load_plugin leaves, however.
struct LoadingMark {
  explicit LoadingMark(const std::string& f) { detail::set_loading(f); }
  ~LoadingMark() { detail::set_loading(""); }
  LoadingMark(const LoadingMark&) = delete;
  LoadingMark& operator=(const LoadingMark&) = delete;
};
std::mutex& load_mutex() {
  static std::mutex m;
  return m;
}
std::string describe(const PluginInfo& i) {
  return fmt::format("smc {} (SystemDef {} B, Scenario {} B, CaseRun {} B, VerifyReport {} B, SimConfig {} B, "
                     "SimResult {} B)",
                     i.smc_version, i.system_def_size, i.scenario_size, i.case_run_size, i.verify_report_size,
                     i.sim_config_size, i.sim_result_size);
}
}  // namespace

static std::vector<std::string> load_checked(const std::string& path);

std::vector<std::string> load_plugin(const std::string& file) {
  std::lock_guard lock(load_mutex());
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw InputError(fmt::format("--plugin {}: no such file (a plug-in is the NAME.smc.so that smc_add_system builds)",
                                 file));
  const std::string path = fs::canonical(file, ec).string();
  for (const auto& p : plugins())
    if (p.file == path) return p.systems;
  for (const auto& [f, why] : refused())
    if (f == path) throw InputError(why);
  (void)systems();  // the built-in systems first: make_systems_from below makes only the plug-in's
  try {
    return load_checked(path);
  } catch (const InputError& e) {
    refused().emplace_back(path, e.what());
    throw;
  }
}

static std::vector<std::string> load_checked(const std::string& path) {
  const LoadingMark mark(path);
  const std::size_t before = detail::registered_makers();
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    detail::drop_makers_from(before);
    const char* why = dlerror();
    throw InputError(fmt::format("plug-in {}: cannot be loaded: {}{}", path, why ? why : "unknown error",
                                 why && std::string(why).find("undefined symbol") != std::string::npos
                                     ? "\n  (a symbol smc does not have: was it built against another smc version? "
                                       "rebuild it against this one)"
                                     : ""));
  }
  using InfoFn = PluginInfo (*)();
  auto info_fn = reinterpret_cast<InfoFn>(dlsym(h, "smc_plugin_info"));
  if (!info_fn) {
    detail::drop_makers_from(before);
    dlclose(h);
    throw InputError(fmt::format("plug-in {}: not an smc plug-in (no smc_plugin_info; build it with smc_add_system "
                                 "from find_package(smc))",
                                 path));
  }
  const PluginInfo mine = this_build_info();
  PluginInfo theirs = info_fn();
  // copied: the plug-in's string is gone once it is unloaded
  const std::string their_version = theirs.smc_version ? theirs.smc_version : "?";
  theirs.smc_version = their_version.c_str();
  const bool same_version = their_version == mine.smc_version;
  const bool same = same_version && theirs.system_def_size == mine.system_def_size &&
                    theirs.scenario_size == mine.scenario_size && theirs.case_run_size == mine.case_run_size &&
                    theirs.verify_report_size == mine.verify_report_size &&
                    theirs.sim_config_size == mine.sim_config_size && theirs.sim_result_size == mine.sim_result_size;
  if (!same) {
    detail::drop_makers_from(before);
    dlclose(h);
    throw InputError(fmt::format("plug-in {}: built against {}, but this is {}; rebuild the plug-in against this smc "
                                 "(find_package(smc) with CMAKE_PREFIX_PATH set to its prefix)",
                                 path, same_version ? describe(theirs) : "smc " + their_version,
                                 same_version ? describe(mine) : fmt::format("smc {}", mine.smc_version)));
  }
  if (detail::registered_makers() == before) {
    dlclose(h);
    throw InputError(fmt::format("plug-in {}: registers no system (SMC_REGISTER_SYSTEM(my_system); missing?)", path));
  }
  std::vector<std::string> names;
  try {
    names = detail::make_systems_from(before, path);
  } catch (...) {
    detail::drop_makers_from(before);
    throw;  // the handle stays open: the plug-in's code may be on the stack of a caught exception
  }
  plugins().push_back({path, names});
  return names;  // the handle stays open for the life of the process
}

std::vector<std::string> plugin_search_path() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("SMC_PLUGIN_PATH")) {
    std::string s = env;
    std::size_t a = 0;
    while (a <= s.size()) {
      const std::size_t b = std::min(s.find(':', a), s.size());
      if (b > a) dirs.push_back(s.substr(a, b - a));
      a = b + 1;
    }
  }
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&plugin_search_path), &info) && info.dli_fname) {
    std::error_code ec;
    const fs::path lib = fs::canonical(info.dli_fname, ec);
    if (!ec) dirs.push_back((lib.parent_path() / "smc" / "plugins").string());
  }
  return dirs;
}

std::vector<std::string> load_plugins_on_search_path() {
  std::vector<std::string> warnings;
  for (const auto& dir : plugin_search_path()) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file(ec) && e.path().filename().string().ends_with(".smc.so")) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      try {
        load_plugin(f);
      } catch (const InputError& e) {  // one stale plug-in must not stop every command
        warnings.push_back(fmt::format("{} (skipped; found in {})", e.what(), dir));
      }
    }
  }
  return warnings;
}

const std::vector<LoadedPlugin>& loaded_plugins() { return plugins(); }

const std::string& system_origin(const std::string& system) {
  (void)systems();
  return detail::origin_of(system);
}

}  // namespace smc::cases
