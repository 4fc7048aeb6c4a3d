// SPDX-License-Identifier: BSD-3-Clause
// example::App's use of CLI11, compiled once into ctrlkit_example_toolkit (see cli.hpp).

#include "common/cli.hpp"

#include <iostream>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

namespace example {

namespace {

// CLI11's messages, said the way ctrlkit says things.
std::string message(const CLI::ParseError& e) {
  const std::string what = e.what();
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    // "The following argument(s) were not expected: --x"
    const std::size_t colon = what.find(": ");
    return "unknown option or argument: " + (colon == std::string::npos ? what : what.substr(colon + 2));
  }
  return what;
}

}  // namespace

App::App(std::string program, std::string summary, Bare)
    : program_(std::move(program)), app_(std::make_unique<CLI::App>(std::move(summary), program_)) {
  app_->set_help_flag("-h,--help", "show this text and exit");
  app_->get_formatter()->column_width(30);
}

App::App(std::string program, std::string summary, std::string default_out)
    : App(std::move(program), std::move(summary), Bare{}) {
  out_ = std::move(default_out);
  app_->add_flag("--json", json_, "print the results as one JSON object on stdout (messages go to stderr)");
  app_->add_option("--out", out_, "folder for CSV and PNG files, created if missing")
      ->type_name("DIR")
      ->default_str(out_);
  app_->add_flag("--no-plot", no_plot_, "do not run gnuplot (CSV files are still written)");
}

App::~App() = default;

App& App::flag(const std::string& name, bool& target, const std::string& help) {
  app_->add_flag(name, target, help);
  return *this;
}

std::optional<int> App::parse(int argc, const char* const* argv) {
  try {
    app_->parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app_->help();
    return exit_ok;
  } catch (const CLI::ParseError& e) {
    std::cerr << program_ << ": " << message(e) << " (see --help)\n";
    return exit_usage;
  }
  return std::nullopt;
}

std::string App::help() const { return app_->help(); }

void App::add(const std::string& name, const std::string& metavar, const std::string& help,
              const std::string& shown_default, std::function<std::string(std::string_view)> convert) {
  CLI::Option* opt = app_->add_option(
      name,
      [name, convert = std::move(convert)](const CLI::results_t& values) {
        const std::string& value = values.back();
        if (const std::string expected = convert(value); !expected.empty())
          throw CLI::ValidationError(fmt::format("bad value '{}' for {}: {}", value, name, expected));
        return true;
      },
      help);
  opt->type_name(metavar);
  if (!shown_default.empty()) opt->default_str(shown_default);
}

}  // namespace example
