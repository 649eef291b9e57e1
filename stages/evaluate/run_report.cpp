#include "run_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/image.hpp"
#include "semap/common/plot.hpp"

namespace semap::evaluate {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t a = std::uint8_t(bytes[i]), b = i + 1 < bytes.size() ? std::uint8_t(bytes[i + 1]) : 0,
                        c = i + 2 < bytes.size() ? std::uint8_t(bytes[i + 2]) : 0;
    const std::uint32_t triple = (a << 16) | (b << 8) | c;
    out += table[(triple >> 18) & 63];
    out += table[(triple >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(triple >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[triple & 63] : '=';
  }
  return out;
}

std::string figure(const std::string& png, const std::string& caption) {
  return "<figure><img alt=\"" + escape(caption) + "\" src=\"data:image/png;base64," + base64(png) + "\"><figcaption>" + escape(caption) +
         "</figcaption></figure>\n";
}

// `code` spans inside already escaped text.
std::string inline_code(const std::string& text) {
  std::string out;
  bool open = false;
  for (const char c : text) {
    if (c == '`') out += (open = !open) ? "<code>" : "</code>";
    else out += c;
  }
  if (open) out += "</code>";
  return out;
}

std::vector<std::string> cells_of(const std::string& row) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|') {
      const auto first = cell.find_first_not_of(' '), last = cell.find_last_not_of(' ');
      cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  return cells;
}

// Where a step's output lies: relative paths are taken from the run folder.
fs::path output_path(const fs::path& run, const json& output) {
  const fs::path p = output.at("path").get<std::string>();
  return p.is_absolute() ? p : run / p;
}

double seconds_of(const json& step, const char* key) {
  if (step.contains(key)) return step.at(key).get<double>();
  if (step.contains("last_run") && step.at("last_run").contains(key)) return step.at("last_run").at(key).get<double>();
  return -1;
}

// The kind of an evaluation's metrics, by the keys each evaluation writes.
std::string metrics_kind(const json& m) {
  if (m.is_array() && !m.empty() && m.front().contains("registered_error")) return "registration";
  if (!m.is_object()) return "";
  if (m.contains("kind")) return m.at("kind").get<std::string>();
  if (m.contains("slam") && m.contains("odometry")) return "slam";
  if (m.contains("containers") && m.contains("queries")) return "map";
  if (m.contains("handles") && m.contains("planes")) return "interpretation";
  if (m.contains("type_right")) return "articulation";
  return "";
}

// What a step's section shows and how to read it, by its stage (and an evaluation's kind).
std::string section_prose(const std::string& stage, const std::string& evaluates) {
  static const std::map<std::string, std::string> by_stage = {
      {"simulate", "The dataset the simulated PR2 recorded: its scan poses over the scene from above. The truth the evaluations compare "
                   "with is kept beside the scans; no stage before the evaluations reads it."},
      {"import", "A recording brought in as a dataset of raw scans: sweeps, images and the pose estimate of every scan."},
      {"colorize", "Every scan's points coloured from the camera images that saw them (occlusion tested against the scan's own depth)."},
      {"preprocess", "Scans cleaned (statistical outliers) with normals and curvature estimated: what registration and interpretation use."},
      {"register", "The scans in one map frame: sweeps of a pose aligned to each other, each scan to the map, then a pose graph over all "
                   "overlapping pairs. Its accuracy is in the registration evaluation below."},
      {"octree", "Registered scans ray cast into an occupancy octree: occupied, free and unknown voxels, and the fringe (free next to "
                 "unknown) that the next best view looks for."},
      {"nbv", "The next best view (Blodow et al. IV-B): the costmap stack, one panel per heading, brighter where a view from there sees "
              "more fringe and occupied voxels and zero where the robot cannot stand; then the sampled views over a top-down map, the "
              "best ranked first."},
      {"explore", "The exploration loop, planner against its baselines: coverage of the truth surface after every scan and against the "
                  "distance driven."},
      {"slam", "Feature SLAM (Trevor et al.): wall lines from the base laser, a factor graph of odometry and line measurements; the "
               "optimised trajectory and the walls from above."},
      {"surfaces", "Horizontal surfaces of every scan, merged in the map: one colour per surface from above, as Trevor et al.'s figure 7."},
      {"planes", "The map's planes along the room's main directions, labelled floor, ceiling, wall, counter top, table, shelf or front."},
      {"fixtures", "Handles and knobs: clusters standing 2.5 to 10 cm in front of the fronts."},
      {"fronts", "Door and drawer front hypotheses: rectangles on the front planes split by colour, edges and fixtures."},
      {"interact", "Every front the robot opened (Algorithm 1): the gripper trajectory and the joint fitted to it, one picture each."},
      {"map", "The semantic map: furniture objects with their parts, joints and extents."},
      {"export", "The map as OWL-DL for KnowRob, URDF and JSON."},
      {"query", "The paper's queries answered over the map."}};
  static const std::map<std::string, std::string> by_evaluation = {
      {"registration", "Registration against the simulator's truth: every scan's pose error relative to the first scan, which anchors the map."},
      {"interpretation", "Planes, handles and knobs, and fronts against the truth boxes: found, missed and false, with their errors."},
      {"articulation", "Every opened front's fitted joint against the truth: type, axis and limits."},
      {"map", "The semantic map against the truth: containers and their types, extents, handles on the right front, and the paper's "
              "queries answered on the map and on the truth's own objects."},
      {"surfaces", "Horizontal surfaces against the model's: found, in one piece, height error, and which the sensor could not see."},
      {"slam", "The SLAM trajectory against the truth, beside odometry alone."},
      {"labelled_surface", "The supporting surface found in a labelled real cloud against its points labelled table (IoU)."}};
  if (stage == "evaluate") {
    const auto it = by_evaluation.find(evaluates);
    return it == by_evaluation.end() ? std::string() : it->second;
  }
  const auto it = by_stage.find(stage);
  return it == by_stage.end() ? std::string() : it->second;
}

}  // namespace

std::string markdown_to_html(const std::string& markdown, int demote) {
  std::istringstream in(markdown);
  std::string line, out, paragraph;
  std::vector<std::string> table;
  auto flush = [&] {
    if (!paragraph.empty()) out += "<p>" + inline_code(escape(paragraph)) + "</p>\n", paragraph.clear();
    if (!table.empty()) {
      out += "<table>\n";
      for (std::size_t r = 0; r < table.size(); ++r) {
        const auto cells = cells_of(table[r]);
        if (r == 1 && std::all_of(cells.begin(), cells.end(), [](const std::string& c) { return c.find_first_not_of("-: ") == std::string::npos; })) continue;
        out += "<tr>";
        for (const auto& c : cells) out += (r == 0 ? "<th>" : "<td>") + inline_code(escape(c)) + (r == 0 ? "</th>" : "</td>");
        out += "</tr>\n";
      }
      out += "</table>\n";
      table.clear();
    }
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) {
      flush();
    } else if (line[0] == '#') {
      flush();
      const std::size_t level = line.find_first_not_of('#');
      const int h = std::min(6, int(level == std::string::npos ? line.size() : level) + demote);
      out += fmt::format("<h{0}>{1}</h{0}>\n", h, inline_code(escape(line.substr(std::min(line.size(), level + 1)))));
    } else if (line[0] == '|') {
      if (!paragraph.empty()) flush();
      table.push_back(line);
    } else {
      if (!table.empty()) flush();
      paragraph += (paragraph.empty() ? "" : " ") + line;
    }
  }
  flush();
  return out;
}

json run_summary(const fs::path& manifest_path) {
  std::ifstream in(manifest_path);
  if (!in) throw InputError(manifest_path.string(), "cannot be read");
  const json manifest = json::parse(in, nullptr, false);
  if (manifest.is_discarded() || !manifest.contains("steps") || !manifest.contains("pipeline"))
    throw InputError(manifest_path.string(), "is not a semap-run manifest (no pipeline and steps)");
  const fs::path run = manifest_path.parent_path();
  json steps = json::array(), missing = json::array(), figures = json::object();
  double total = 0, slowest_seconds = -1;
  std::string slowest;
  for (const auto& s : manifest.at("steps")) {
    json step = {{"name", s.value("name", "")}, {"stage", s.value("stage", "")}, {"status", s.value("status", "")}};
    for (const char* key : {"wall_seconds", "cpu_seconds", "peak_rss_mb"}) step[key] = seconds_of(s, key);
    step["timed_this_run"] = s.contains("wall_seconds");
    if (step["wall_seconds"].get<double>() >= 0) total += step["wall_seconds"].get<double>();
    if (step["wall_seconds"].get<double>() > slowest_seconds) slowest_seconds = step["wall_seconds"].get<double>(), slowest = step["name"];
    if (s.contains("outputs"))
      for (const auto& [name, o] : s.at("outputs").items())
        if (!fs::exists(output_path(run, o))) missing.push_back(o.at("path"));
    // The figures the papers give, from this run's evaluations.
    if (s.value("stage", "") == "register" && step["wall_seconds"].get<double>() >= 0) figures["registration_seconds"] = step["wall_seconds"];
    if (s.value("stage", "") == "evaluate" && s.contains("outputs") && s.at("outputs").contains("metrics")) {
      const fs::path file = output_path(run, s.at("outputs").at("metrics"));
      const json m = fs::exists(file) ? json::parse(read_file(file), nullptr, false) : json();
      const std::string kind = metrics_kind(m);
      step["evaluates"] = kind;
      if (kind == "registration") {
        figures["registration_median_cm"] = m.front().at("registered_error").at("median_cm");
        figures["registration_worst_cm"] = m.front().at("registered_error").at("worst_cm");
      } else if (kind == "interpretation") {
        figures["handles_found"] = m.at("handles").at("matched"), figures["handles_truth"] = m.at("handles").at("truth");
        figures["handles_false"] = m.at("handles").at("false").size();
      } else if (kind == "articulation") {
        figures["joints_right"] = m.at("type_right"), figures["interactions"] = m.at("interactions");
      } else if (kind == "map") {
        int equal = 0, queries = 0;
        int equal_observable = 0;
        for (const auto& [name, q] : m.at("queries").items())
          equal += q.value("equal", false), equal_observable += q.value("equal_where_observable", q.value("equal", false)), ++queries;
        figures["queries_equal"] = equal, figures["queries"] = queries, figures["queries_equal_where_observable"] = equal_observable;
      } else if (kind == "surfaces" && !figures.contains("surfaces_found")) {
        figures["surfaces_found"] = m.at("found"), figures["surfaces_truth"] = m.at("truth_surfaces");
        figures["surfaces_observable"] = m.value("observable", 0), figures["surfaces_observable_met"] = m.value("observable_one_piece_within_1cm", 0);
        figures["surfaces_false"] = m.at("false_surfaces");
        json lost = json::array();
        for (const auto& r : m.at("per_truth_surface"))
          if (!r.at("found").get<bool>()) lost.push_back(r.at("object"));
        figures["surfaces_not_found"] = lost;
      } else if (kind == "slam") {
        figures["slam_rms_cm"] = m.at("slam").at("rms_cm"), figures["odometry_rms_cm"] = m.at("odometry").at("rms_cm");
      }
    }
    steps.push_back(step);
  }
  return {{"pipeline", manifest.at("pipeline")}, {"threads", manifest.value("threads", 0)}, {"steps", steps}, {"total_wall_seconds", total},
          {"slowest_step", slowest}, {"slowest_wall_seconds", std::max(0.0, slowest_seconds)}, {"figures", figures}, {"missing", missing}};
}

std::string run_report_html(const fs::path& manifest_path, const json& summary) {
  const json manifest = json::parse(read_file(manifest_path));
  const fs::path run = manifest_path.parent_path();
  const json& f = summary.at("figures");
  std::string body;
  // The papers' figures beside this run's.
  std::string papers = "<table>\n<tr><th>figure</th><th>paper</th><th>this run</th></tr>\n";
  auto row = [&](const std::string& what, const std::string& paper, const std::string& ours) {
    papers += "<tr><td>" + escape(what) + "</td><td>" + escape(paper) + "</td><td>" + escape(ours) + "</td></tr>\n";
  };
  if (f.contains("handles_found"))
    row("handles found (Blodow et al.)", "17 of 18", fmt::format("{} of {}, {} false", f.at("handles_found").get<int>(), f.at("handles_truth").get<int>(),
                                                                 f.at("handles_false").get<int>()));
  if (f.contains("registration_seconds"))
    row("registration of the scans (Blodow et al.: 13 clouds of about 120 000 points)", "360 s (512 s for plain ICP)",
        fmt::format("{:.1f} s, {:.2f} cm median error", f.at("registration_seconds").get<double>(), f.value("registration_median_cm", 0.0)));
  if (f.contains("joints_right"))
    row("joint type of the opened fronts", "every opened front", fmt::format("{} of {}", f.at("joints_right").get<int>(), f.at("interactions").get<int>()));
  if (f.contains("queries"))
    row("the paper's queries as on the truth", "3 of 3",
        fmt::format("{} of {} ({} of {} over the surfaces the laser saw from above)", f.at("queries_equal").get<int>(), f.at("queries").get<int>(),
                    f.value("queries_equal_where_observable", f.at("queries_equal").get<int>()), f.at("queries").get<int>()));
  if (f.contains("surfaces_found")) {
    std::string lost;
    for (const auto& n : f.at("surfaces_not_found")) lost += (lost.empty() ? "" : ", ") + n.get<std::string>();
    row("horizontal surfaces (Trevor et al.)", "missed a sideboard and a set of shelves (500 points, 10 cm rules)",
        fmt::format("{} of {} found ({} of {} observable in one piece within 1 cm), {} false; not found: {}", f.at("surfaces_found").get<int>(),
                    f.at("surfaces_truth").get<int>(), f.at("surfaces_observable_met").get<int>(), f.at("surfaces_observable").get<int>(),
                    f.at("surfaces_false").get<int>(), lost.empty() ? "none" : lost));
  }
  if (f.contains("slam_rms_cm"))
    row("SLAM trajectory error, RMS", "-", fmt::format("{:.2f} cm (odometry {:.2f} cm)", f.at("slam_rms_cm").get<double>(), f.at("odometry_rms_cm").get<double>()));
  papers += "</table>\n";
  body += "<h2 id=\"papers\">The papers' figures beside this run's</h2>\n<p>What Blodow et al. (IROS 2011) and Trevor et al. report for their "
          "kitchens beside what this run measured against its truth; a row appears when the run has the step that measures it.</p>\n" +
          papers;

  std::string contents = "<li><a href=\"#papers\">The papers' figures</a></li>\n";
  for (const auto& s : manifest.at("steps")) {
    if (!s.contains("outputs")) continue;
    std::string section;
    for (const auto& [name, o] : s.at("outputs").items()) {
      const fs::path p = output_path(run, o);
      if (!fs::exists(p)) continue;
      const std::string ext = p.extension().string();
      if (ext == ".png") section += figure(read_file(p), o.at("path").get<std::string>());
      // A folder's own pictures (a dataset's top-down view, one per interaction), not those
      // of folders inside it (an exploration's every step).
      if (fs::is_directory(p)) {
        std::vector<fs::path> pictures;
        for (const auto& entry : fs::directory_iterator(p))
          if (entry.is_regular_file() && entry.path().extension() == ".png") pictures.push_back(entry.path());
        std::sort(pictures.begin(), pictures.end());
        for (const auto& picture : pictures)
          section += figure(read_file(picture), (fs::path(o.at("path").get<std::string>()) / picture.filename()).string());
        // What a dataset lacks (skipped meshes, fronts not opened), in its own words.
        if (fs::is_regular_file(p / "notes.md")) section += markdown_to_html(read_file(p / "notes.md"), 2);
      }
      if (ext == ".md") section += markdown_to_html(read_file(p), 2);
      // Registration: the error of every scan against the truth, drawn.
      if (ext == ".json" && name == "metrics") {
        const json m = json::parse(read_file(p), nullptr, false);
        if (metrics_kind(m) == "registration" && m.front().contains("scan_error_cm")) {
          Chart chart;
          chart.title = "registration error per scan";
          chart.x_label = "scan";
          chart.y_label = "error (cm)";
          const auto& r = m.front();
          Curve registered{"registered", palette_colour(0), {}, {}};
          const auto errors = r.at("scan_error_cm").get<std::vector<double>>();
          for (std::size_t k = 0; k < errors.size(); ++k) registered.x.push_back(double(k)), registered.y.push_back(errors[k]);
          chart.x_max = std::max(1.0, double(errors.size()) - 1);
          chart.y_max = std::max(0.5, 1.2 * *std::max_element(errors.begin(), errors.end()));
          chart.curves = {registered};
          const auto png = encode_png(line_chart(chart, 640, 320));
          section += figure(std::string(png.begin(), png.end()), "registration error per scan against the truth");
        }
      }
    }
    if (section.empty()) continue;
    std::string evaluates;
    for (const auto& step : summary.at("steps"))
      if (step.at("name") == s.value("name", "")) evaluates = step.value("evaluates", "");
    const std::string prose = section_prose(s.value("stage", ""), evaluates);
    if (!prose.empty()) section = "<p>" + escape(prose) + "</p>\n" + section;
    const std::string name = s.value("name", ""), id = "step-" + name;
    contents += "<li><a href=\"#" + escape(id) + "\">" + escape(name) + "</a></li>\n";
    body += "<h2 id=\"" + escape(id) + "\">" + escape(name) + " <small>(semap-" + escape(s.value("stage", "")) + ")</small></h2>\n" + section;
  }

  // Timings.
  std::string timings = fmt::format("<p>{:.1f} s in all; the slowest step is {} ({:.1f} s). Steps that were up to date show the time of their last run.</p>\n",
                                    summary.at("total_wall_seconds").get<double>(), summary.at("slowest_step").get<std::string>(),
                                    summary.at("slowest_wall_seconds").get<double>());
  timings += "<table>\n<tr><th>step</th><th>stage</th><th>status</th><th>wall s</th><th>cpu s</th><th>peak MB</th></tr>\n";
  for (const auto& s : summary.at("steps")) {
    auto number = [&](const char* key, const char* format) {
      const double v = s.at(key).get<double>();
      return v < 0 ? std::string("-") : fmt::format(fmt::runtime(format), v);
    };
    timings += "<tr><td>" + escape(s.at("name")) + "</td><td>" + escape(s.at("stage")) + "</td><td>" + escape(s.at("status")) +
               (s.at("timed_this_run").get<bool>() ? "" : " (last run)") + "</td><td>" + number("wall_seconds", "{:.2f}") + "</td><td>" +
               number("cpu_seconds", "{:.2f}") + "</td><td>" + number("peak_rss_mb", "{:.0f}") + "</td></tr>\n";
  }
  timings += "</table>\n";
  contents += "<li><a href=\"#timings\">Timings and memory</a></li>\n";
  body += "<h2 id=\"timings\">Timings and memory</h2>\n" + timings;
  if (!summary.at("missing").empty()) {
    body += "<p>Listed in the manifest but missing:";
    for (const auto& m : summary.at("missing")) body += " <code>" + escape(m.get<std::string>()) + "</code>";
    body += "</p>\n";
  }

  const std::string title = "semap run: " + summary.at("pipeline").get<std::string>();
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + escape(title) +
         "</title>\n<style>\nbody{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\n"
         "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:2px 6px;font-size:0.9em}th{background:#eee}\n"
         "img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}figcaption{font-size:0.85em;color:#555}\nsmall{color:#666}\n</style>\n</head>\n<body>\n<h1>" +
         escape(title) + "</h1>\n<p>Pipeline file <code>" + escape(manifest.value("pipeline_file", "")) + "</code>, " +
         std::to_string(manifest.value("threads", 0)) + " threads, seed " + std::to_string(manifest.value("seed", 0)) + ".</p>\n<ul>\n" + contents +
         "</ul>\n" + body + "</body>\n</html>\n";
}

}  // namespace semap::evaluate
