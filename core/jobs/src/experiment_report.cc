// Plots (OpenCV, PNG) and the self-contained HTML report of `demogen experiment`.
#include "experiment_report.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "demogen/core/text.h"

namespace demogen::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct Series {
  std::string name;
  std::vector<double> values;  // in [0, max]; < 0: not measured
  cv::Scalar color;            // BGR
};

// a horizontal grouped bar chart: a row per category, a bar per series, values 0..1
cv::Mat BarChart(const std::string& title, const std::vector<std::string>& categories, const std::vector<Series>& series) {
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double scale = 0.42;
  const int bar = 12, gap = 10, left = 190, right = 60, top = 54, width = 720;
  const int row = bar * static_cast<int>(series.size()) + gap;
  const int height = top + row * static_cast<int>(categories.size()) + 34;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, title, {12, 22}, font, 0.55, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  // legend
  int x = 12;
  for (const auto& s : series) {
    cv::rectangle(img, {x, 32}, {x + 12, 44}, s.color, cv::FILLED);
    cv::putText(img, s.name, {x + 17, 43}, font, scale, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    int baseline = 0;
    x += 17 + cv::getTextSize(s.name, font, scale, 1, &baseline).width + 18;
  }
  const int plot_w = width - left - right;
  // grid at 0, 0.25, ..., 1 and the 0.5 the paper counts a group accomplished at
  const int bottom = top + row * static_cast<int>(categories.size());
  for (int k = 0; k <= 4; ++k) {
    const int gx = left + plot_w * k / 4;
    cv::line(img, {gx, top - 4}, {gx, bottom}, k == 2 ? cv::Scalar(120, 120, 120) : cv::Scalar(225, 225, 225), 1);
    cv::putText(img, Fixed(k / 4.0, 2), {gx - 12, bottom + 16}, font, 0.38, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  }
  for (size_t c = 0; c < categories.size(); ++c) {
    const int y0 = top + row * static_cast<int>(c);
    cv::putText(img, categories[c], {8, y0 + row / 2 + 3}, font, scale, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    for (size_t s = 0; s < series.size(); ++s) {
      const int y = y0 + bar * static_cast<int>(s);
      const double v = c < series[s].values.size() ? series[s].values[c] : -1;
      if (v < 0) {
        cv::putText(img, "-", {left + 4, y + bar - 2}, font, 0.35, cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
        continue;
      }
      const int w = static_cast<int>(std::clamp(v, 0.0, 1.0) * plot_w);
      cv::rectangle(img, {left, y + 1}, {left + std::max(w, 1), y + bar - 1}, series[s].color, cv::FILLED);
      cv::putText(img, Fixed(v, 2), {left + w + 4, y + bar - 2}, font, 0.35, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    }
  }
  return img;
}

Status WritePng(const fs::path& path, const cv::Mat& img) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", img, bytes)) return InternalError(path.string() + ": PNG encoding failed");
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) return UnavailableError("cannot write " + path.string());
  return OkStatus();
}

const ordered_json* Eval(const ordered_json& split, const char* policy, const char* set) {
  if (!split.contains("policies") || !split["policies"].contains(policy) || !split["policies"][policy].contains(set)) {
    return nullptr;
  }
  return &split["policies"][policy][set];
}

double TaskRate(const ordered_json* eval, const std::string& task) {
  if (eval == nullptr || !(*eval)["tasks"].contains(task)) return -1;
  return (*eval)["tasks"][task]["rate"].get<double>();
}

std::string Escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// inline markup of one escaped line: **bold**, *italic*, `code`
std::string Inline(const std::string& raw) {
  const std::string text = Escape(raw);
  std::string out;
  bool bold = false, italic = false, code = false;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && text.compare(i, 2, "**") == 0) {
      out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
    } else if (!code && text[i] == '*' && (italic || (i + 1 < text.size() && text[i + 1] != ' '))) {
      out += italic ? "</em>" : "<em>";
      italic = !italic;
    } else {
      out += text[i];
    }
  }
  if (code) out += "</code>";
  if (bold) out += "</strong>";
  if (italic) out += "</em>";
  return out;
}

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string s = line;
  if (!s.empty() && s.front() == '|') s.erase(0, 1);
  if (!s.empty() && s.back() == '|') s.pop_back();
  std::string cell;
  for (char c : s) {
    if (c == '|') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  cells.push_back(cell);
  for (auto& c : cells) {
    const size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
    c = a == std::string::npos ? "" : c.substr(a, b - a + 1);
  }
  return cells;
}

std::string Base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8) | uint8_t(bytes[i + 2]);
    out += table[v >> 18];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const uint32_t v = uint8_t(bytes[i]) << 16;
    out += table[v >> 18];
    out += table[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8);
    out += table[v >> 18];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

Expected<std::string> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("report: cannot read " + path.string());
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

}  // namespace

Expected<std::vector<Plot>> WriteReportPlots(const ordered_json& results, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return UnavailableError("cannot create " + dir.string() + ": " + ec.message());
  std::vector<Plot> plots;
  const cv::Scalar expert(180, 130, 60), generated(60, 140, 240), accepted(90, 170, 60), physical(170, 170, 170);
  for (const auto& split : results["splits"]) {
    const std::string zero = split["zero_shot"].get<std::string>();
    std::vector<std::string> tasks;
    for (const auto& t : split["zero_shot_tasks"]) tasks.push_back(t.get<std::string>());
    // success per zero-shot task, expert only against expert + generated
    const std::string gen = results["provenance"].value("generated_policy", std::string("experts + generated demos"));
    Series e{"expert only", {}, expert}, g{gen, {}, generated};
    for (const auto& t : tasks) {
      e.values.push_back(TaskRate(Eval(split, "expert_only", "zero_shot"), t));
      g.values.push_back(TaskRate(Eval(split, "expert_generated", "zero_shot"), t));
    }
    std::vector<Series> success;
    if (Eval(split, "expert_only", "zero_shot")) success.push_back(e);
    if (Eval(split, "expert_generated", "zero_shot") || success.empty()) success.push_back(g);
    Plot p{dir / (zero + "-success.png"),
           "Zero-shot success per task (" + zero + "), the policy on the few-shot experts only and on " + gen + "; the line at 0.5 is where the paper counts a group accomplished"};
    DEMOGEN_RETURN_IF_ERROR(WritePng(p.file, BarChart("zero-shot success per task: " + zero, tasks, success)));
    plots.push_back(p);
    // label agreement per task
    if (split.contains("labels")) {
      Series a{"mean agreement with the executed actions", {}, generated};
      bool any = false;
      for (const auto& t : tasks) {
        const auto& l = split["labels"].contains(t) ? split["labels"][t] : ordered_json();
        const bool measured = l.is_object() && l.contains("agreement_mean");
        a.values.push_back(measured ? l["agreement_mean"].get<double>() : -1);
        any = any || measured;
      }
      if (any) {
        Plot q{dir / (zero + "-labels.png"), "Labels of the generated demos (" + zero +
                                                 "): mean per-dimension agreement with the actions the generator executed"};
        DEMOGEN_RETURN_IF_ERROR(WritePng(q.file, BarChart("label agreement per task: " + zero, tasks, {a})));
        plots.push_back(q);
      }
    }
    // validation: physical and accepted shares per task
    if (split.contains("validation") && !split["validation"].empty()) {
      Series ph{"physical", {}, physical}, ac{"accepted", {}, accepted};
      for (const auto& t : tasks) {
        const auto& v = split["validation"].contains(t) ? split["validation"][t] : ordered_json();
        const bool has = v.is_object() && v["demos"].get<int64_t>() > 0;
        ph.values.push_back(has ? v["physical_rate"].get<double>() : -1);
        ac.values.push_back(has ? v["acceptance_rate"].get<double>() : -1);
      }
      Plot q{dir / (zero + "-validation.png"),
             "Validation of the labelled generated demos (" + zero + "): shares physical and accepted per task"};
      DEMOGEN_RETURN_IF_ERROR(WritePng(q.file, BarChart("validation per task: " + zero, tasks, {ph, ac})));
      plots.push_back(q);
    }
  }
  return plots;
}

std::string MarkdownToHtml(const std::string& markdown) {
  std::istringstream in(markdown);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::ostringstream html;
  std::string paragraph;
  auto flush = [&] {
    if (!paragraph.empty()) html << "<p>" << Inline(paragraph) << "</p>\n";
    paragraph.clear();
  };
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    if (line.empty()) {
      flush();
    } else if (line.rfind("## ", 0) == 0) {
      flush();
      html << "<h2>" << Inline(line.substr(3)) << "</h2>\n";
    } else if (line.rfind("# ", 0) == 0) {
      flush();
      html << "<h1>" << Inline(line.substr(2)) << "</h1>\n";
    } else if (line.front() == '|') {
      flush();
      html << "<table>\n";
      bool header = i + 1 < lines.size() && lines[i + 1].rfind("|---", 0) == 0;
      for (; i < lines.size() && !lines[i].empty() && lines[i].front() == '|'; ++i) {
        if (lines[i].rfind("|---", 0) == 0) continue;
        const char* tag = header ? "th" : "td";
        html << "<tr>";
        for (const auto& c : Cells(lines[i])) html << "<" << tag << ">" << Inline(c) << "</" << tag << ">";
        html << "</tr>\n";
        header = false;
      }
      --i;
      html << "</table>\n";
    } else {
      paragraph += (paragraph.empty() ? "" : " ") + line;
    }
  }
  flush();
  return html.str();
}

Expected<std::string> ReportHtml(const std::string& title, const std::string& markdown, const std::vector<Plot>& plots,
                                 const std::vector<ReportVideo>& videos) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << Escape(title)
       << "</title>\n<style>\n"
          "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\n"
          "table{border-collapse:collapse;margin:0.8em 0;font-size:0.9em}\n"
          "th,td{border:1px solid #ccc;padding:0.25em 0.6em;text-align:left}\nth{background:#f3f3f3}\n"
          "figure{margin:1em 0}figcaption{font-size:0.9em;color:#555}\nvideo{width:256px;margin-right:1em}\n"
          ".videos{display:flex;flex-wrap:wrap;gap:1em}\n"
          "</style>\n</head>\n<body>\n";
  html << MarkdownToHtml(markdown);
  if (!plots.empty()) {
    html << "<h2>Plots</h2>\n";
    for (const auto& p : plots) {
      DEMOGEN_ASSIGN_OR_RETURN(std::string bytes, ReadBytes(p.file));
      html << "<figure><img alt=\"" << Escape(p.caption) << "\" src=\"data:image/png;base64," << Base64(bytes)
           << "\"><figcaption>" << Escape(p.caption) << "</figcaption></figure>\n";
    }
  }
  if (!videos.empty()) {
    html << "<h2>Videos</h2>\n<div class=\"videos\">\n";
    for (const auto& v : videos) {
      DEMOGEN_ASSIGN_OR_RETURN(std::string bytes, ReadBytes(v.file));
      html << "<figure><video controls muted loop preload=\"auto\" src=\"data:video/mp4;base64," << Base64(bytes)
           << "\"></video><figcaption>" << Escape(v.caption) << "</figcaption></figure>\n";
    }
    html << "</div>\n";
  }
  // the page's own check: which images decoded and which videos loaded their metadata
  html << "<script>\n"
          "window.addEventListener('load', function () {\n"
          "  var images = Array.prototype.slice.call(document.images);\n"
          "  var decoded = images.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;\n"
          "  var videos = Array.prototype.slice.call(document.querySelectorAll('video'));\n"
          "  Promise.all(videos.map(function (v) {\n"
          "    if (v.readyState >= 1) return Promise.resolve(v.videoWidth > 0);\n"
          "    return new Promise(function (done) {\n"
          "      v.addEventListener('loadedmetadata', function () { done(v.videoWidth > 0); });\n"
          "      v.addEventListener('error', function () { done(false); });\n"
          "    });\n"
          "  })).then(function (loaded) {\n"
          "    document.body.setAttribute('data-check', 'images ' + decoded + '/' + images.length + ' videos ' +\n"
          "      loaded.filter(function (x) { return x; }).length + '/' + videos.length);\n"
          "  });\n"
          "});\n"
          "</script>\n</body>\n</html>\n";
  return html.str();
}

}  // namespace demogen::core
