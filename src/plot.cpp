// Figures through gnuplot: script and data generation, running gnuplot, atomic output.
#include "scanbound/plot.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"

#include "detail/temp_files.hpp"

extern char** environ;

namespace scanbound::plot {

namespace fs = std::filesystem;

namespace {

// Text from user data (probe names and notes, file names, units, labels) reaches gnuplot only as
// single-quoted string constants: inside single quotes gnuplot processes no escape and no `backquote`
// command substitution (inside double quotes it runs the backquoted text as a shell command, so
// double quotes are never used for data). A quote is doubled. A line break cannot be written inside single quotes, so a
// multi-line text is the concatenation 'line 1'."\n".'line 2' (the only double-quoted constant is
// that fixed "\n"). Every other control character becomes a space.
std::string q(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') out += "'.\"\\n\".'";
    else if (c == '\'') out += "''";
    else if (u < 0x20 || u == 0x7f) out += ' ';
    else out += c;
  }
  return out + "'";
}

// Text for a gnuplot comment line: one line, so that nothing after a line break in the data can
// become a command (and no trailing backslash continues the comment over the next line).
std::string comment_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    out += (u < 0x20 || u == 0x7f || c == '\\') ? ' ' : c;
  }
  return out;
}

std::string num(double v) { return fmt::format("{:.10g}", v); }

const char* const default_colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b",
                                      "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#d62728"};

bool usable(double v, bool log_axis) { return std::isfinite(v) && (!log_axis || v > 0); }

// Whether a series has anything gnuplot can draw on this panel's axes (an empty block would make
// gnuplot warn "Skipping data file with no valid points").
bool drawable(const Series& s, const Panel& p) {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  for (std::size_t i = 0; i < n; ++i)
    if (usable(s.x[i], p.log_x) && usable(s.y[i], p.log_y)) return true;
  return false;
}

bool drawable(const HeatMap& h) {
  return h.x.size() >= 2 && h.y.size() >= 2 && h.z.size() == h.x.size() * h.y.size();
}

const char* style_name(Style s) {
  switch (s) {
    case Style::lines: return "lines";
    case Style::points: return "points";
    case Style::linespoints: return "linespoints";
    case Style::impulses: return "impulses";
    case Style::steps: return "steps";
  }
  return "lines";
}

std::string stem_of(const std::string& path) {
  fs::path p(path);
  return (p.parent_path() / p.stem()).string();
}

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::atomic<int> temp_counter{0};

std::string unique_tag() { return fmt::format("{}-{}", ::getpid(), temp_counter++); }

// Runs `argv` with stdin from /dev/null and stdout+stderr into `log`; returns the exit status
// (-1 if it could not be started: errno-like code in *spawn_error).
int run_program(const std::vector<std::string>& args, const fs::path& log, int* spawn_error) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  *spawn_error = rc;
  if (rc != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Whether a figure ends as its format requires: an SVG with its closing </svg>, a PNG with its IEND
// chunk (the last 12 bytes: length 0, "IEND", CRC ae 42 60 82), a PDF with %%EOF in its last kilobyte.
bool figure_complete(const std::string& bytes, Format format) {
  switch (format) {
    case Format::svg: {
      const auto end = bytes.find_last_not_of(" \t\r\n");
      return end != std::string::npos && end >= 5 && bytes.compare(end - 5, 6, "</svg>") == 0;
    }
    case Format::png: {
      static const char iend[] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', '\xae', '\x42', '\x60', '\x82'};
      return bytes.size() >= 12 && bytes.compare(bytes.size() - 12, 12, std::string(iend, 12)) == 0;
    }
    case Format::pdf:
      return bytes.find("%%EOF", bytes.size() > 1024 ? bytes.size() - 1024 : 0) != std::string::npos;
  }
  return false;
}

bool is_executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

const std::string install_hint =
    "install it with `apt-get install gnuplot-nox` (or `make deps`), or set SCANBOUND_GNUPLOT to "
    "the gnuplot program";

}  // namespace

Format format_from_path(const std::string& path, const std::string& option) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".svg") return Format::svg;
  if (ext == ".png") return Format::png;
  if (ext == ".pdf") return Format::pdf;
  throw InputError(option, path, "has an unsupported figure extension: use .svg, .png or .pdf");
}

std::string find_gnuplot() {
  const char* env = std::getenv("SCANBOUND_GNUPLOT");
  std::string name = env && *env ? env : "gnuplot";
  if (name.find('/') != std::string::npos) {
    if (is_executable(name)) return name;
    throw InputError("SCANBOUND_GNUPLOT", name,
                     "is not an executable gnuplot: point it to gnuplot, or unset it and " + install_hint);
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    std::size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    fs::path dir = dirs.substr(start, end - start);
    if (dir.empty()) dir = ".";
    if (is_executable(dir / name)) return (dir / name).string();
    start = end + 1;
  }
  throw InputError("gnuplot", name,
                   fmt::format("was not found in PATH ({}): figures need gnuplot; {}", dirs,
                               install_hint));
}

void check_plot_path(const std::string& path, const std::string& option) {
  if (path.empty()) return;
  (void)format_from_path(path, option);
  fs::path p(path);
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(option, path, fmt::format("cannot be written: folder '{}' does not exist", dir.string()));
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(option, path, fmt::format("cannot be written: folder '{}' is not writable", dir.string()));
  if (fs::is_directory(p, ec)) throw InputError(option, path, "is a directory: give a file name");
  (void)find_gnuplot();
}

std::string gnuplot_data(const Figure& f) {
  std::string out;
  int block = 0;
  auto begin_block = [&](const std::string& what) {
    if (block > 0) out += "\n\n";
    out += fmt::format("# block {}: {}\n", block++, comment_text(what));
  };
  for (const auto& p : f.panels) {
    for (const auto& s : p.series) {
      if (!drawable(s, p)) continue;
      begin_block(s.label.empty() ? p.title : s.label);
      const std::size_t n = std::min(s.x.size(), s.y.size());
      bool gap = false;
      for (std::size_t i = 0; i < n; ++i) {
        if (!usable(s.x[i], p.log_x) || !usable(s.y[i], p.log_y)) {
          if (!gap) out += '\n';  // one blank line: the curve is broken, same block
          gap = true;
          continue;
        }
        gap = false;
        out += num(s.x[i]) + ' ' + num(s.y[i]) + '\n';
      }
    }
    for (const auto& h : p.heatmaps) {
      if (!drawable(h)) continue;
      begin_block("heat map " + h.z_label);
      for (std::size_t iy = 0; iy < h.y.size(); ++iy) {
        for (std::size_t ix = 0; ix < h.x.size(); ++ix) {
          const double z = h.z[iy * h.x.size() + ix];
          out += num(h.x[ix]) + ' ' + num(h.y[iy]) + ' ' + num(std::isfinite(z) ? z : 0.0) + '\n';
        }
        out += '\n';
      }
    }
  }
  return out;
}

std::string gnuplot_script(const Figure& f, Format format, const std::string& default_data,
                           const std::string& default_out) {
  const int cols = std::max(1, f.columns);
  const int rows = std::max<int>(1, (static_cast<int>(f.panels.size()) + cols - 1) / cols);
  const int w = f.width_px;
  const int h = f.height_px > 0 ? f.height_px : 330 * rows + (f.title.empty() ? 0 : 30);
  std::string s;
  s += "# scanbound figure: " + comment_text(f.title) + "\n";
  s += "# Re-draw with:  gnuplot " + comment_text(fs::path(default_out).stem().string()) +
       ".gp   (from this folder; data in " + comment_text(default_data) + ")\n";
  s += "if (!exists(\"datafile\")) datafile = " + q(default_data) + "\n";
  s += "if (!exists(\"outfile\")) outfile = " + q(default_out) + "\n";
  s += "set encoding utf8\n";
  switch (format) {
    case Format::svg:
      s += fmt::format("set terminal svg size {},{} fixed noenhanced font 'Sans,11' background '#ffffff'\n", w, h);
      break;
    case Format::png:
      s += fmt::format("set terminal pngcairo size {},{} noenhanced font 'Sans,10' background '#ffffff'\n", w, h);
      break;
    case Format::pdf:
      s += fmt::format("set terminal pdfcairo size {:.2f}in,{:.2f}in noenhanced font 'Sans,9'\n", w / 100.0, h / 100.0);
      break;
  }
  s += "set output outfile\n";
  // Long figure titles are wrapped at a space near 95 characters.
  std::string title = f.title;
  for (std::size_t line_start = 0; title.size() - line_start > 95;) {
    const std::size_t cut = title.rfind(' ', line_start + 95);
    if (cut == std::string::npos || cut <= line_start) break;
    title[cut] = '\n';
    line_start = cut + 1;
  }
  s += fmt::format("set multiplot layout {},{} title {} font ',13'\n", rows, cols, q(title));
  int block = 0;
  for (const auto& p : f.panels) {
    s += "\n# panel: " + comment_text(p.title) + "\n";
    s += "reset\n";
    s += "set grid xtics ytics mxtics mytics lc rgb '#dddddd' lw 0.5\n";
    const bool heat_map = std::any_of(p.heatmaps.begin(), p.heatmaps.end(), [](const HeatMap& h) { return drawable(h); });
    s += "set mxtics\nset mytics\nset border lw 1\nset autoscale xfix\n";
    // Curves get 5 % room above and below; a heat map fills its axes exactly (no empty margin).
    s += heat_map ? "set offsets 0, 0, 0, 0\n" : "set offsets 0, 0, graph 0.05, graph 0.05\n";
    s += "set title " + q(p.title) + "\n";
    s += "set xlabel " + q(p.x_label) + "\n";
    s += "set ylabel " + q(p.y_label) + "\n";
    if (p.log_x) s += "set logscale x\nset format x '%g'\n";
    if (p.log_y) s += "set logscale y\nset format y '%g'\n";
    auto range = [](double lo, double hi) {
      return fmt::format("[{}:{}]", std::isfinite(lo) ? num(lo) : "*", std::isfinite(hi) ? num(hi) : "*");
    };
    // An automatic axis whose data span a single value (one acceleration, a constant series) gets
    // +-5 % (or +-1 at zero) around it: gnuplot would warn "empty x range" and adjust it itself.
    double x_min = p.x_min, x_max = p.x_max, y_min = p.y_min, y_max = p.y_max;
    auto widen_single_value = [](const std::vector<const std::vector<double>*>& data, bool log, double& lo, double& hi) {
      if (std::isfinite(lo) || std::isfinite(hi)) return;
      double a = std::numeric_limits<double>::infinity(), b = -a;
      for (const auto* d : data)
        for (double v : *d)
          if (std::isfinite(v) && (!log || v > 0)) a = std::min(a, v), b = std::max(b, v);
      if (!(a == b)) return;
      const double d = a == 0 ? 1.0 : 0.05 * std::fabs(a);
      lo = log ? a / 1.1 : a - d;
      hi = log ? a * 1.1 : a + d;
    };
    if (!heat_map) {
      std::vector<const std::vector<double>*> xs, ys;
      for (const auto& se : p.series) xs.push_back(&se.x), ys.push_back(&se.y);
      widen_single_value(xs, p.log_x, x_min, x_max);
      std::vector<double> hl;
      for (const auto& h : p.hlines) hl.push_back(h.y);
      ys.push_back(&hl);
      widen_single_value(ys, p.log_y, y_min, y_max);
    }
    if (std::isfinite(x_min) || std::isfinite(x_max)) s += "set xrange " + range(x_min, x_max) + "\n";
    if (std::isfinite(y_min) || std::isfinite(y_max)) s += "set yrange " + range(y_min, y_max) + "\n";
    if (p.legend == "off") s += "unset key\n";
    else s += "set key " + p.legend + " Left reverse opaque box lc rgb '#bbbbbb' samplen 2.5 spacing 1.1\n";
    int obj = 1;
    for (const auto& b : p.bands) {
      s += fmt::format("set object {} rect from {}, graph 0 to {}, graph 1 fc rgb {} fs transparent solid {} noborder behind\n",
                       obj, num(b.x_from), num(b.x_to), q(b.color), num(b.opacity));
      if (!b.label.empty()) {
        const double mid = p.log_x && b.x_from > 0 ? std::sqrt(b.x_from * b.x_to) : 0.5 * (b.x_from + b.x_to);
        s += fmt::format("set label {} {} at {}, graph 0.96 center tc rgb '#336633'\n", obj, q(b.label), num(mid));
      }
      ++obj;
    }
    int marker_row = 0;
    for (const auto& m : p.markers) {
      s += fmt::format("set arrow {} from {}, graph 0 to {}, graph 1 nohead dt 2 lw 1.2 lc rgb {}\n", obj, num(m.x),
                       num(m.x), q(m.color));
      if (!m.label.empty())
        s += fmt::format("set label {} {} at {}, graph {} left offset 0.4,0 tc rgb {} front\n", obj, q(m.label),
                         num(m.x), num(0.88 - 0.08 * (marker_row++ % 4)), q(m.color));
      ++obj;
    }
    std::vector<std::string> items;
    for (const auto& hm : p.heatmaps) {
      if (!drawable(hm)) continue;
      s += "set cblabel " + q(hm.z_label) + "\n";
      s += "set palette defined (0 '#ffffff', 1 '#fde0a0', 2 '#f08030', 3 '#b01010', 4 '#300000')\n";
      s += "set autoscale xfix\nset autoscale yfix\n";
      items.push_back(fmt::format("datafile index {} using 1:2:3 with image notitle", block++));
      break;
    }
    int k = 0;
    for (const auto& sr : p.series) {
      if (!drawable(sr, p)) continue;
      const std::string color = sr.color.empty() ? default_colors[k % 10] : sr.color;
      ++k;
      std::string item = fmt::format("datafile index {} using 1:2 with {} lw {} lc rgb {}", block++,
                                     style_name(sr.style), num(sr.width), q(color));
      if (sr.style == Style::points || sr.style == Style::linespoints)
        item += fmt::format(" pt 7 ps {}", num(sr.point_size));
      if (sr.dashed) item += " dt 2";
      item += sr.label.empty() ? " notitle" : " title " + q(sr.label);
      items.push_back(item);
    }
    for (const auto& hl : p.hlines) {
      if (p.log_y && !(hl.y > 0)) continue;
      std::string item = fmt::format("{} with lines dt 3 lw 1.5 lc rgb {}", num(hl.y), q(hl.color));
      item += hl.label.empty() ? " notitle" : " title " + q(hl.label);
      items.push_back(item);
    }
    if (items.empty()) throw std::logic_error("plot panel '" + p.title + "' has nothing to draw");
    if (!p.hlines.empty()) s += "set samples 2\n";
    s += "plot ";
    for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", \\\n     " : "") + items[i];
    s += "\n";
  }
  s += "\nunset multiplot\nset output\n";
  return s;
}

void render(const Figure& f, const std::string& path, const RenderOptions& opt) {
  const Format format = format_from_path(path);
  check_plot_path(path);
  const std::string gnuplot = find_gnuplot();
  // A symbolic link is followed (the figure replaces its target; the link stays a link).
  const fs::path target = detail::output_target(path, "figure file");
  fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");

  // Script and data: in a private temporary folder (or next to the figure when kept).
  const std::string tag = unique_tag();
  fs::path work = fs::temp_directory_path() / ("scanbound-plot-" + tag);
  fs::create_directories(work);
  // Interrupted (Ctrl-C): the handler removes the work folder's files, the folder and the figure's
  // temporary (detail::TempGuard); otherwise Cleanup does.
  const detail::TempGuard guard_dir(work, true), guard_gp(work / "figure.gp"), guard_dat(work / "figure.dat"),
      guard_log(work / "gnuplot.log");
  struct Cleanup {
    fs::path dir, tmp_out;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
      if (!tmp_out.empty()) fs::remove(tmp_out, ec);
    }
  } cleanup{work, {}};

  const std::string data = gnuplot_data(f);
  const std::string stem = stem_of(path);
  const std::string data_name = fs::path(stem).filename().string() + ".dat";
  const std::string script = gnuplot_script(f, format, data_name, target.filename().string());
  for (const auto& [name, text] : {std::pair{"figure.dat", &data}, std::pair{"figure.gp", &script}}) {
    std::ofstream out(work / name, std::ios::binary);
    out << *text;
    out.close();
    if (!out)
      throw InputError("figure file", path,
                       fmt::format("cannot be drawn: the temporary folder '{}' could not take the figure's {} "
                                   "(disk full? set TMPDIR to another folder)",
                                   work.string(), name == std::string("figure.dat") ? "data" : "script"));
  }
  fs::path tmp_out = dir / (".scanbound-tmp-" + tag + "-" + target.filename().string());
  cleanup.tmp_out = tmp_out;
  const detail::TempGuard guard_out(tmp_out);
  const fs::path log = work / "gnuplot.log";
  auto gq = [](const std::string& s) { return q(s); };
  const std::string vars =
      "datafile = " + gq((work / "figure.dat").string()) + "; outfile = " + gq(tmp_out.string());
  int spawn_error = 0;
  const int rc = run_program({gnuplot, "-e", vars, (work / "figure.gp").string()}, log, &spawn_error);
  if (rc < 0)
    throw InputError("figure file", path,
                     fmt::format("cannot be drawn: gnuplot '{}' could not be started ({}); {}", gnuplot,
                                 std::strerror(spawn_error), install_hint));
  std::string messages = read_all(log);
  while (!messages.empty() && (messages.back() == '\n' || messages.back() == ' ')) messages.pop_back();
  if (rc != 0 || !messages.empty())
    throw PlotError(fmt::format("gnuplot {} drawing '{}'{}: {}", rc != 0 ? "failed" : "warned", path,
                                rc != 0 ? fmt::format(" (exit status {})", rc) : std::string(),
                                messages.empty() ? "(no message)" : messages));
  std::error_code ec;
  if (!fs::is_regular_file(tmp_out, ec) || fs::file_size(tmp_out, ec) == 0)
    throw PlotError(fmt::format("gnuplot wrote no figure for '{}'", path));
  // gnuplot exits 0 when its output could not be written completely (a full disk): the figure is
  // taken only when it ends as its format must.
  if (!figure_complete(read_all(tmp_out), format))
    throw InputError("figure file", path,
                     fmt::format("could not be written completely (disk full?): gnuplot's {} stops after {} bytes",
                                 format == Format::svg ? "SVG" : format == Format::png ? "PNG" : "PDF",
                                 fs::file_size(tmp_out, ec)));
  if (opt.keep_script) {
    write_file_atomic(stem + ".dat", data);
    write_file_atomic(stem + ".gp", script);
  }
  fs::rename(tmp_out, target, ec);
  if (ec) throw InputError("figure file", path, "cannot be written: " + ec.message());
  cleanup.tmp_out.clear();
}

std::string render_svg_inline(const Figure& f) {
  fs::path work = fs::temp_directory_path() / ("scanbound-inline-" + unique_tag());
  fs::create_directories(work);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{work};
  const fs::path out = work / "figure.svg";
  render(f, out.string());
  std::string svg = read_all(out);
  const auto pos = svg.find("<svg");
  if (pos == std::string::npos) throw PlotError("gnuplot's SVG has no <svg> element");
  return svg.substr(pos);
}

}  // namespace scanbound::plot
