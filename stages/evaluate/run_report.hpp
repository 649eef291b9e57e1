#pragma once
// The report of a whole run: from a semap-run manifest, every step's pictures and evaluation
// reports in pipeline order, the registration error per scan drawn, the papers' figures beside
// this run's, and the timings and peak memory per step (the slowest named). One self-contained
// HTML file (pictures embedded as data URIs, no script, no external resource) and its figures
// as JSON with stable keys.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace semap::evaluate {

// InputError naming the manifest when it is not a semap-run manifest; artifacts it lists that
// are missing are left out of the report and named in `missing`.
nlohmann::json run_summary(const std::filesystem::path& manifest);
std::string run_report_html(const std::filesystem::path& manifest, const nlohmann::json& summary);

// The markdown the stages write (headings, paragraphs, pipe tables, `code`) as HTML, headings
// moved down `demote` levels; everything else escaped.
std::string markdown_to_html(const std::string& markdown, int demote);

}  // namespace semap::evaluate
