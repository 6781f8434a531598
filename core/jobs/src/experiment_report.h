// The experiment's plots and its self-contained HTML report (not installed).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demogen/status.h"

namespace demogen::core {

/// One plot written: its file and what it shows.
struct Plot {
  std::filesystem::path file;
  std::string caption;
};

/// PNG plots of an experiment's results (results.json's object) under `dir`: per split, the
/// zero-shot success per task of the policy on experts only and on experts + generated demos,
/// the labels' agreement per task (when measured) and the validation's acceptance per task
/// (when validated).
Expected<std::vector<Plot>> WriteReportPlots(const nlohmann::ordered_json& results, const std::filesystem::path& dir);

/// A video to embed: its file and a caption.
struct ReportVideo {
  std::filesystem::path file;
  std::string caption;
};

/// The report as one HTML file with nothing outside it: the markdown report's headings,
/// paragraphs and tables, the plots and the videos inlined as data URIs. The page checks itself
/// once loaded: body's data-check attribute reads "images I/N videos V/M", the images that
/// decoded and the videos whose metadata loaded.
Expected<std::string> ReportHtml(const std::string& title, const std::string& markdown, const std::vector<Plot>& plots,
                                 const std::vector<ReportVideo>& videos);

/// Markdown as the reports write it (headings, paragraphs, pipe tables, **bold**, *italic*,
/// `code`) to HTML, every character of the text escaped.
std::string MarkdownToHtml(const std::string& markdown);

}  // namespace demogen::core
