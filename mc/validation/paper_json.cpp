// `mmrel paper --json`, written with the report writers' JSON helpers.
#include "mmrel/mc/io/detail/json_support.hpp"
#include "mmrel/mc/io/report_json.hpp"
#include "mmrel/mc/validation/paper.hpp"

namespace mmrel::mc {

using json_detail::json;

std::string paperReportJson(const std::vector<PaperValue>& values, const PaperBounds& bounds, int indent) {
  json list = json::array();
  for (const PaperValue& v : values) {
    json e = {{"section", v.section},
              {"quantity", v.quantity},
              {"printed", v.printed},
              {"computed", v.computed},
              {"relative_difference", v.relative_difference},
              {"reproducible", v.reproducible}};
    if (v.reproducible) {
      e["matches"] = v.matches;
      e["tolerance"] = v.tolerance;
    } else {
      e["reason"] = v.reason;
    }
    list.push_back(e);
  }
  json report = {{"values", list}, {"all_reproducible_match", allReproducibleMatch(values)}};
  report["every_method"] = json::object();
  json_detail::addMethodsJson(report["every_method"]["series"], bounds.series_system.series);
  json_detail::addMethodsJson(report["every_method"]["parallel"], bounds.parallel_system.parallel);
  return json_detail::dumpReport(report, indent);
}

}  // namespace mmrel::mc
