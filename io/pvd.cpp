#include "io/pvd.h"

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "io/atomic_file.h"

namespace vksph::io {

namespace {

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string format_g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

PvdSeries::PvdSeries(std::string pvd_path) : path_(std::move(pvd_path)) {
  std::error_code ec;
  if (std::filesystem::exists(path_, ec)) entries_ = read_pvd(path_);
}

void PvdSeries::add(double time, const std::string& relative_file) {
  bool replaced = false;
  for (auto& e : entries_)
    if (e.file == relative_file) {
      e.time = time;
      replaced = true;
    }
  if (!replaced) entries_.push_back(PvdEntry{time, relative_file, 0, ""});
  write();
}

std::vector<PvdEntry> PvdSeries::truncate_after(double t) {
  std::vector<PvdEntry> kept, dropped;
  for (auto& e : entries_) (e.time > t ? dropped : kept).push_back(std::move(e));
  entries_ = std::move(kept);
  write();
  return dropped;
}

void PvdSeries::write() const { write_file_atomic(path_, to_xml(entries_)); }

std::string PvdSeries::to_xml(const std::vector<PvdEntry>& entries) {
  std::string s =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const auto& e : entries) {
    s += "    <DataSet timestep=\"" + format_g17(e.time) + "\" group=\"" + xml_escape(e.group) + "\" part=\"" +
         std::to_string(e.part) + "\" file=\"" + xml_escape(e.file) + "\"/>\n";
  }
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

std::vector<PvdEntry> PvdSeries::read_pvd(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error(path + ": no such file");

  std::string errors;
  vtkNew<vtkCallbackCommand> cb;
  cb->SetClientData(&errors);
  cb->SetCallback([](vtkObject*, unsigned long event, void* client, void* data) {
    auto* errs = static_cast<std::string*>(client);
    if (event == vtkCommand::ErrorEvent && data) {
      if (!errs->empty()) *errs += "; ";
      *errs += static_cast<const char*>(data);
      while (!errs->empty() && errs->back() == '\n') errs->pop_back();
    }
  });
  vtkNew<vtkXMLDataParser> parser;
  parser->AddObserver(vtkCommand::ErrorEvent, cb);
  parser->AddObserver(vtkCommand::WarningEvent, cb);
  parser->SetFileName(path.c_str());
  if (!parser->Parse() || !errors.empty())
    throw std::runtime_error(path + ": malformed PVD (XML parse error" + (errors.empty() ? "" : ": " + errors) + ")");

  vtkXMLDataElement* root = parser->GetRootElement();
  if (!root || std::string(root->GetName() ? root->GetName() : "") != "VTKFile")
    throw std::runtime_error(path + ": malformed PVD: the root element is not <VTKFile>");
  const char* type = root->GetAttribute("type");
  if (!type || std::string(type) != "Collection")
    throw std::runtime_error(path + ": malformed PVD: VTKFile type is not \"Collection\"");
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  if (!coll) throw std::runtime_error(path + ": malformed PVD: no <Collection> element");

  std::vector<PvdEntry> out;
  for (int i = 0; i < coll->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* ds = coll->GetNestedElement(i);
    if (std::string(ds->GetName() ? ds->GetName() : "") != "DataSet") continue;
    PvdEntry e;
    const char* file = ds->GetAttribute("file");
    if (!file || !*file)
      throw std::runtime_error(path + ": malformed PVD: DataSet " + std::to_string(i) + " has no file attribute");
    e.file = file;
    if (const char* ts = ds->GetAttribute("timestep")) {
      char* end = nullptr;
      errno = 0;
      e.time = std::strtod(ts, &end);
      while (end && (*end == ' ' || *end == '\t')) ++end;
      if (end == ts || *end != '\0' || errno == ERANGE)
        throw std::runtime_error(path + ": malformed PVD: DataSet " + std::to_string(i) + " has timestep=\"" +
                                 ts + "\"");
    }
    if (const char* part = ds->GetAttribute("part")) e.part = std::atoi(part);
    if (const char* group = ds->GetAttribute("group")) e.group = group;
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace vksph::io
