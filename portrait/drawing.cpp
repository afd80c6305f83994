#include "portrait/drawing.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "common/check.hpp"
#include "portrait/colours.hpp"

namespace toonface::portrait {
namespace {

using json = nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

std::optional<Point> xy(const json& j) {
  if (!j.is_array() || j.size() < 2 || !j[0].is_number() || !j[1].is_number()) return std::nullopt;
  return Point{j[0].get<double>(), j[1].get<double>()};
}

std::optional<std::vector<Point>> points_of(const json& j) {
  if (!j.is_array()) return std::nullopt;
  std::vector<Point> out;
  for (const json& p : j) {
    auto q = xy(p);
    if (!q) return std::nullopt;
    out.push_back(*q);
  }
  return out;
}

// The part's outline in its own coordinates (before the anchor), or nullopt
// for a kind not drawn here (eyelid, mouth) or a malformed one.
std::optional<std::vector<Point>> outline_of(const json& shape, std::string& why) {
  if (!shape.is_object() || shape.size() != 1) {
    why = "a shape of exactly one kind";
    return std::nullopt;
  }
  // (Not items(): its proxy values are temporaries, and a reference to
  // their key outlives them.)
  const std::string kind = shape.begin().key();
  const json& s = shape.begin().value();
  std::vector<Point> out;
  if (kind == "polygon") {
    auto p = points_of(s);
    if (!p || p->size() < 3) {
      why = "a polygon of 3 or more [x, y]";
      return std::nullopt;
    }
    return p;
  }
  const double tilt = s.is_object() ? s.value("tilt_deg", 0.0) * kPi / 180 : 0;
  if (kind == "ellipse") {
    const auto c = s.is_object() ? xy(s.value("centre", json())) : std::nullopt;
    const auto r = s.is_object() ? xy(s.value("radii", json())) : std::nullopt;
    if (!c || !r) {
      why = "an ellipse's centre and radii";
      return std::nullopt;
    }
    for (int i = 0; i < 48; ++i) {
      const double a = 2 * kPi * i / 48;
      out.push_back({c->x + r->x * std::cos(a), c->y + r->y * std::sin(a)});
    }
  } else if (kind == "band") {
    const auto upper = s.is_object() ? points_of(s.value("upper", json())) : std::nullopt;
    const auto lower = s.is_object() ? points_of(s.value("lower", json())) : std::nullopt;
    if (!upper || !lower || upper->size() < 2 || upper->size() != lower->size()) {
      why = "a band's upper and lower lines of equal length";
      return std::nullopt;
    }
    out = *upper;
    out.insert(out.end(), lower->rbegin(), lower->rend());
  } else if (kind == "path") {
    const auto start = s.is_object() ? xy(s.value("start", json())) : std::nullopt;
    const json curves = s.is_object() ? s.value("curves", json()) : json();
    if (!start || !curves.is_array()) {
      why = "a path's start and curves";
      return std::nullopt;
    }
    Point p0 = *start;
    out.push_back(p0);
    for (const json& c : curves) {
      if (!c.is_array() || c.size() != 6 ||
          !std::all_of(c.begin(), c.end(), [](const json& v) { return v.is_number(); })) {
        why = "a path's curves as [c1x, c1y, c2x, c2y, x, y]";
        return std::nullopt;
      }
      const Point c1{c[0].get<double>(), c[1].get<double>()};
      const Point c2{c[2].get<double>(), c[3].get<double>()};
      const Point p3{c[4].get<double>(), c[5].get<double>()};
      for (int i = 1; i <= 8; ++i) {
        const double t = i / 8.0, u = 1 - t;
        out.push_back(
            {u * u * u * p0.x + 3 * u * u * t * c1.x + 3 * u * t * t * c2.x + t * t * t * p3.x,
             u * u * u * p0.y + 3 * u * u * t * c1.y + 3 * u * t * t * c2.y + t * t * t * p3.y});
      }
      p0 = p3;
    }
  } else {
    return std::nullopt;  // eyelid, mouth: not drawn here (why stays empty)
  }
  if (tilt != 0)
    for (Point& p : out)
      p = {p.x * std::cos(tilt) - p.y * std::sin(tilt),
           p.x * std::sin(tilt) + p.y * std::cos(tilt)};
  return out;
}

std::optional<cv::Scalar> colour_of(const json& j,
                                    const std::map<std::string, std::string>& palette) {
  if (j.is_string()) {
    std::string s = j.get<std::string>();
    if (s == "none") return std::nullopt;
    if (!s.empty() && s[0] == '$') {
      const auto it = palette.find(s.substr(1));
      if (it == palette.end()) return std::nullopt;
      s = it->second;
    }
    if (s.size() == 9) s.resize(7);  // #rrggbbaa: the alpha is the opacity's business
    if (!is_hex_colour(s)) return std::nullopt;
    const long v = std::strtol(s.c_str() + 1, nullptr, 16);
    return cv::Scalar(static_cast<double>(v & 255), static_cast<double>((v >> 8) & 255),
                      static_cast<double>((v >> 16) & 255));
  }
  if (j.is_object() && j.contains("linear") && j["linear"].contains("colours") &&
      j["linear"]["colours"].is_array() && j["linear"]["colours"].size() == 2) {
    const auto a = colour_of(j["linear"]["colours"][0], palette);
    const auto b = colour_of(j["linear"]["colours"][1], palette);
    if (a && b) return (*a + *b) * 0.5;
  }
  return std::nullopt;
}

// A constant, or keys [[at, value], ...] on a parameter read at its rest (0).
double opacity_of(const json& part) {
  const json o = part.value("opacity", json(1.0));
  if (o.is_number()) return std::clamp(o.get<double>(), 0.0, 1.0);
  if (o.is_object() && o.contains("keys") && o["keys"].is_array() && !o["keys"].empty()) {
    const json& first = o["keys"].front();
    if (first.is_array() && first.size() == 2 && first[1].is_number())
      return std::clamp(first[1].get<double>(), 0.0, 1.0);
  }
  return 1.0;
}

// `layer` over `canvas` where `mask` is set, at `opacity`.
void blend(cv::Mat& canvas, const cv::Mat& layer, const cv::Mat& mask, double opacity) {
  if (opacity >= 1) {
    layer.copyTo(canvas, mask);
    return;
  }
  cv::Mat mixed;
  cv::addWeighted(layer, opacity, canvas, 1 - opacity, 0, mixed);
  mixed.copyTo(canvas, mask);
}

struct Placed {
  const json* part = nullptr;
  std::vector<Point> outline;  // head units, anchor applied
  std::string layer;
  std::size_t order = 0;
};

}  // namespace

Status draw_parts(cv::Mat& canvas, const DrawingFrame& frame, const json& parts,
                  const std::vector<std::string>& layers,
                  const std::map<std::string, std::string>& palette) {
  TOONFACE_CHECK(canvas.type() == CV_8UC3 && canvas.size() == frame.size_px,
                 "draw_parts(): expected a BGR canvas of the frame's size");
  if (!parts.is_array()) return Error{"parts: expected a list"};
  std::map<std::string, Placed> by_name;
  std::vector<Placed> placed;
  std::map<std::string, Point> anchors;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const json& part = parts[k];
    const std::string name = part.value("name", "");
    Placed p;
    if (part.contains("mirror_of")) {
      const auto it =
          by_name.find(part["mirror_of"].is_string() ? part["mirror_of"].get<std::string>() : "");
      if (it == by_name.end()) {
        if (anchors.contains(part["mirror_of"].is_string() ? part["mirror_of"].get<std::string>()
                                                           : ""))
          continue;  // the mirror of a kind not drawn here
        return Error{"part '" + name + "': mirror_of names no earlier part"};
      }
      p = it->second;
      for (Point& q : p.outline) q.x = -q.x;
      std::reverse(p.outline.begin(), p.outline.end());
      p.order = k;
      anchors[name] = {-anchors[it->first].x, anchors[it->first].y};
    } else {
      Point anchor{0, 0};
      if (part.contains("anchor_of")) {
        const auto a =
            anchors.find(part["anchor_of"].is_string() ? part["anchor_of"].get<std::string>() : "");
        if (a == anchors.end())
          return Error{"part '" + name + "': anchor_of names no earlier part"};
        anchor = a->second;
      } else if (part.contains("anchor")) {
        const auto a = xy(part["anchor"]);
        if (!a) return Error{"part '" + name + "': anchor: expected [x, y, z]"};
        anchor = *a;
      }
      anchors[name] = anchor;
      std::string why;
      auto outline = outline_of(part.value("shape", json()), why);
      if (!outline) {
        if (!why.empty()) return Error{"part '" + name + "': shape: expected " + why};
        continue;  // a kind not drawn here
      }
      for (Point& q : *outline) q = {q.x + anchor.x, q.y + anchor.y};
      p.part = &part;
      p.outline = std::move(*outline);
      p.layer = part.value("layer", "");
      p.order = k;
    }
    by_name[name] = p;
    placed.push_back(std::move(p));
  }
  auto rank = [&](const std::string& layer) {
    return std::find(layers.begin(), layers.end(), layer) - layers.begin();
  };
  std::stable_sort(placed.begin(), placed.end(),
                   [&](const Placed& a, const Placed& b) { return rank(a.layer) < rank(b.layer); });
  // 1/16 px: fillPoly's sub-pixel shift, so small parts keep their shape.
  auto to_px = [&](const std::vector<Point>& outline) {
    std::vector<cv::Point> px;
    for (const Point& q : outline) {
      const cv::Point2d d = frame.to_px(q);
      px.emplace_back(static_cast<int>(std::lround(d.x * 16)),
                      static_cast<int>(std::lround(d.y * 16)));
    }
    return px;
  };
  for (const Placed& p : placed) {
    const std::vector<cv::Point> px = to_px(p.outline);
    // A clipped part (a beard cut to the face) is drawn only inside its
    // target's outline, as the renderer cuts it.
    cv::Mat clip;
    if (const json& c = p.part->value("clip", json()); c.is_string()) {
      const auto target = by_name.find(c.get<std::string>());
      if (target == by_name.end())
        return Error{"part '" + p.part->value("name", "") + "': clip names no part drawn here"};
      clip = cv::Mat::zeros(canvas.size(), CV_8UC1);
      cv::fillPoly(clip, std::vector<std::vector<cv::Point>>{to_px(target->second.outline)},
                   cv::Scalar(255), cv::LINE_8, 4);
    }
    auto cut = [&](cv::Mat& mask) {
      if (!clip.empty()) cv::bitwise_and(mask, clip, mask);
    };
    const double opacity = opacity_of(*p.part);
    cv::Mat mask = cv::Mat::zeros(canvas.size(), CV_8UC1);
    cv::Mat layer(canvas.size(), CV_8UC3);
    if (const auto fill = colour_of(p.part->value("fill", json("none")), palette)) {
      cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{px}, cv::Scalar(255), cv::LINE_8, 4);
      cut(mask);
      layer.setTo(*fill);
      blend(canvas, layer, mask, opacity);
    }
    const json stroke = p.part->value("stroke", json());
    if (stroke.is_object()) {
      const auto ink = colour_of(stroke.value("colour", json("none")), palette);
      const double width_px = stroke.value("width", 0.0) * frame.px_per_unit;
      if (ink && width_px > 0) {
        mask.setTo(0);
        cv::polylines(mask, std::vector<std::vector<cv::Point>>{px}, stroke.value("closed", false),
                      cv::Scalar(255), std::max(1, static_cast<int>(std::lround(width_px))),
                      cv::LINE_8, 4);
        cut(mask);
        layer.setTo(*ink);
        blend(canvas, layer, mask, opacity);
      }
    }
  }
  return Status::success();
}

}  // namespace toonface::portrait
