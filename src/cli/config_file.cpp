// The configuration file: the lowest layer under flags and the environment.
#include <cstdlib>
#include <filesystem>
#include <istream>
#include <memory>

#include "cli_common.hpp"

namespace scadas::cli {
namespace {

// CLI11 reads the config file before the environment and lets a file value
// block an option's environment variable. The design's order is flags, then
// environment, then file, so the file's items for options whose variable is
// set are dropped here, before CLI11 sees them.
class EnvironmentFirstConfig : public CLI::ConfigTOML {
 public:
  explicit EnvironmentFirstConfig(const CLI::App* app) : app_(app) {}

  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    std::vector<CLI::ConfigItem> read = CLI::ConfigTOML::from_config(input);
    std::vector<CLI::ConfigItem> kept;
    for (CLI::ConfigItem& item : read) {
      if (!ShadowedByEnvironment(item)) kept.push_back(std::move(item));
    }
    return kept;
  }

 private:
  bool ShadowedByEnvironment(const CLI::ConfigItem& item) const {
    const CLI::App* app = app_;
    for (const std::string& parent : item.parents) {
      std::vector<const CLI::App*> sub =
          app->get_subcommands([&parent](const CLI::App* a) { return a->get_name() == parent; });
      if (sub.empty()) return false;  // CLI11 reports the unknown section
      app = sub.front();
    }
    const CLI::Option* opt = app->get_option_no_throw("--" + item.name);
    if (!opt || opt->get_envname().empty()) return false;
    const char* value = std::getenv(opt->get_envname().c_str());
    return value && *value;
  }

  const CLI::App* app_;
};

// $XDG_CONFIG_HOME/scadas/config.toml, else ~/.config/scadas/config.toml.
std::string DefaultConfigPath() {
  namespace fs = std::filesystem;
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x)
    return (fs::path(x) / "scadas" / "config.toml").string();
  if (const char* home = std::getenv("HOME"); home && *home)
    return (fs::path(home) / ".config" / "scadas" / "config.toml").string();
  return "";
}

}  // namespace

Status UseConfigFile(CLI::App& app) {
  std::string path = DefaultConfigPath();
  bool named = false;
  if (const char* env = std::getenv("SCADAS_CONFIG"); env && *env) {
    path = env;
    named = true;
  }
  // A file the environment names must exist (the default one may not).
  std::error_code ec;
  if (named && !std::filesystem::is_regular_file(path, ec)) {
    return Status::InvalidArgument("SCADAS_CONFIG names " + path + ", which is not a file");
  }
  app.config_formatter(std::make_shared<EnvironmentFirstConfig>(&app));
  app.allow_config_extras(CLI::config_extras_mode::error);  // a misspelt key is an error
  app.set_config("--config", path,
                 "Settings file (TOML: a global option's long name per line, e.g. "
                 "backend = \"openai\"; [serve] etc. for a subcommand's). Flags win over "
                 "the environment, the environment over this file. Default $SCADAS_CONFIG, "
                 "else $XDG_CONFIG_HOME/scadas/config.toml or ~/.config/scadas/config.toml "
                 "when it exists");
  return Status::Ok();
}

}  // namespace scadas::cli
