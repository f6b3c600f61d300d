#include "pipeline/texture_report.h"

#include <cstdio>

#include "core/error.h"
#include "output/atomic_file.h"
#include "output/json_writer.h"

namespace vktex {

std::string textureReportJson(const TextureJobReport& r) {
    JsonWriter j;
    auto u = [](size_t v) { return static_cast<uint64_t>(v); };
    j.beginObject();
    j.key("output").value(r.output.string());
    j.key("device").value(r.device);
    j.key("visibility_method").value(r.visibility_method);
    j.key("texel_transfer").value(r.affine_transfer ? "affine" : "rectified");
    j.key("texel_mode").value(r.blend ? "blend" : "mosaic");
    j.key("mesh").beginObject();
    j.key("faces").value(u(r.faces));
    j.key("vertices").value(u(r.vertices_in));
    j.key("degenerate_faces_dropped").value(u(r.mesh_degenerate_dropped));
    j.key("bad_index_faces_dropped").value(u(r.mesh_bad_index_dropped));
    j.key("non_manifold_edges").value(u(r.non_manifold_edges));
    j.key("open_edges").value(u(r.open_edges));
    j.endObject();
    j.key("faces").beginObject();
    j.key("textured").value(u(r.faces_textured));
    j.key("partially_textured").value(u(r.faces_partial));
    j.key("untextured").value(u(r.faces_untextured));
    j.key("smaller_than_a_texel").value(u(r.faces_without_texel));
    j.endObject();
    j.key("charts").beginObject();
    j.key("count").value(u(r.charts));
    j.key("faces_split_for_overlap").value(u(r.overlap_splits));
    j.key("faces_recharted").value(u(r.recharted_faces));
    j.key("downscaled").value(u(r.downscaled_charts));
    j.endObject();
    j.key("atlas").beginObject();
    j.key("pages").beginArray();
    for (const auto& [w, h] : r.pages) j.beginObject().key("width").value(w).key("height").value(h).endObject();
    j.endArray();
    j.key("fill_ratio").value(r.atlas_fill_ratio);
    j.key("sampled_texels").value(u(r.fill.sampled_texels));
    j.key("hole_texels_filled").value(u(r.fill.hole_texels));
    j.key("hole_texels_face_colour").value(u(r.fill.face_colour_texels));
    j.key("gutter_texels_dilated").value(u(r.fill.dilated_texels));
    j.endObject();
    j.key("photos").beginObject();
    j.key("total").value(u(r.photos_total));
    j.key("found").value(u(r.photos_found));
    j.key("excluded").value(u(r.photos_excluded));
    j.key("per_photo").beginArray();
    for (const PhotoUse& p : r.photos)
        j.beginObject()
            .key("name").value(p.name)
            .key("faces_chosen").value(u(p.faces_chosen))
            .key("sample_tiles").value(p.sample_tiles)
            .key("sampled").value(p.used)
            .endObject();
    j.endArray();
    j.endObject();
    const QualityReport& q = r.quality;
    j.key("quality").beginObject();
    j.key("photo_consistency").beginObject();
    j.key("run").value(q.consistency_run);
    j.key("rejected_pairs").value(u(q.rejected_pairs));
    j.key("faces_with_rejections").value(u(q.faces_with_rejections));
    j.key("rejected_per_photo").beginArray();
    for (uint32_t n : q.rejected_per_photo) j.value(uint64_t{n});
    j.endArray();
    j.endObject();
    j.key("exposure").beginObject();
    j.key("run").value(q.exposure_run);
    j.key("log_rms_before").value(q.exposure_rms_before);
    j.key("log_rms_after").value(q.exposure_rms_after);
    j.key("gains").beginArray();
    for (const glm::vec3& g : q.gains)
        j.beginArray().value(double{g.x}).value(double{g.y}).value(double{g.z}).endArray();
    j.endArray();
    j.endObject();
    j.key("mrf").beginObject();
    j.key("run").value(q.mrf_run);
    j.key("energy_before").value(q.energy_before);
    j.key("energy_after").value(q.energy_after);
    j.key("seams_before").value(u(q.seams_before));
    j.key("seams_after").value(u(q.seams_after));
    j.key("regions_before").value(u(q.regions_before));
    j.key("regions_after").value(u(q.regions_after));
    j.key("faces_changed").value(u(q.mrf_faces_changed));
    j.key("chart_seam_length").value(q.seam_length);
    j.endObject();
    const TexelConsistencyReport& tc = q.texel_consistency;
    j.key("texel_consistency").beginObject();
    j.key("run").value(tc.run);
    j.key("owned_texels").value(tc.owned_texels);
    j.key("checked_texels").value(tc.checked_texels);
    j.key("unverified_texels").value(tc.unverified_texels);
    j.key("disagreement_texels").value(tc.disagreement_texels);
    j.key("disagreement_share").value(tc.owned_texels ? double(tc.disagreement_texels) / double(tc.owned_texels) : 0.0);
    j.key("undecided_texels").value(tc.undecided_texels);
    j.key("changed_texels").value(tc.changed_texels);
    j.key("rejected_fallback_texels").value(tc.rejected_fallback_texels);
    j.key("changed_per_photo").beginArray();
    for (size_t p = 0; p < r.photos.size(); ++p)
        j.value(p < tc.changed_per_photo.size() ? tc.changed_per_photo[p] : uint64_t{0});
    j.endArray();
    j.key("blocks").value(tc.blocks);
    j.key("blocks_with_rejections").value(tc.blocks_with_rejections);
    j.key("extended_faces").value(uint64_t{tc.extended_faces});
    j.key("exposure_corrections").beginArray();
    for (const glm::vec3& g : tc.exposure_corrections)
        j.beginArray().value(double{g.x}).value(double{g.y}).value(double{g.z}).endArray();
    j.endArray();
    j.endObject();
    j.key("feather").beginObject();
    j.key("run").value(q.feather_run);
    j.key("switch_pairs").value(u(q.feather.switch_pairs));
    j.key("offsets_applied").value(u(q.feather.offsets_applied));
    j.key("offsets_skipped").value(u(q.feather.offsets_skipped));
    j.key("texels_changed").value(u(q.feather.texels_changed));
    j.endObject();
    const SeamLevellingReport& sl = q.seam_levelling;
    j.key("seam_levelling").beginObject();
    j.key("run").value(q.seam_levelling_run);
    j.key("seam_edges").value(u(sl.seam_edges));
    j.key("seam_length").value(sl.seam_length);
    j.key("crease_edges").value(u(sl.crease_edges));
    j.key("seam_points").value(u(sl.seam_points));
    j.key("vertex_pairs").value(u(sl.seam_pairs));
    j.key("outlier_points").value(u(sl.outlier_points));
    j.key("chart_vertices").value(u(sl.chart_vertices));
    j.key("rms_before").value(sl.rms_before);
    j.key("rms_after_global").value(sl.rms_after_global);
    j.key("rms_after_local").value(sl.rms_after_local);
    j.key("max_offset").value(sl.max_offset);
    j.key("texels_global").value(u(sl.texels_global));
    j.key("texels_local").value(u(sl.texels_local));
    j.endObject();
    j.endObject();
    j.key("stages").beginArray();
    for (const StageTiming& s : r.stages)
        j.beginObject().key("name").value(s.name).key("wall_ms").value(s.wall_ms).key("gpu_ms").value(s.gpu_ms)
            .key("overlapped").value(s.overlapped).endObject();
    j.endArray();
    j.key("total_ms").value(r.total_ms);
    j.key("peak_memory_mb").value(r.peak_memory_mb);
    j.key("warnings").beginArray();
    for (const std::string& w : r.warnings) j.value(w);
    j.endArray();
    j.endObject();
    return j.str();
}

void writeTextureReport(const std::filesystem::path& path, const TextureJobReport& report) {
    const std::string json = textureReportJson(report);
    writeFileAtomically(path, [&](std::ostream& out) { out << json; });
}

std::string textureReportSummary(const TextureJobReport& r) {
    std::string s;
    char line[512];
    std::snprintf(line, sizeof line, "faces: %zu textured, %zu partially (holes filled from neighbours), %zu untextured (no photo sees them)\n",
                  r.faces_textured, r.faces_partial, r.faces_untextured);
    s += line;
    std::string pages;
    for (const auto& [w, h] : r.pages) pages += cat(pages.empty() ? "" : ", ", w, "x", h);
    std::snprintf(line, sizeof line, "atlas: %zu charts on %zu page(s) (%s), fill %.0f%%\n", r.charts, r.pages.size(),
                  pages.c_str(), 100.0 * r.atlas_fill_ratio);
    s += line;
    const QualityReport& q = r.quality;
    if (q.consistency_run || q.exposure_run || q.mrf_run) {
        std::snprintf(line, sizeof line,
                      "quality: %zu (face, photo) pairs rejected as inconsistent; exposure log-RMS %.3f -> %.3f; "
                      "MRF energy %.1f -> %.1f, seams %zu -> %zu (chart seams %.4g mesh units long)\n",
                      q.rejected_pairs, q.exposure_rms_before, q.exposure_rms_after, q.energy_before, q.energy_after,
                      q.seams_before, q.seams_after, q.seam_length);
        s += line;
    }
    if (q.texel_consistency.run) {
        const TexelConsistencyReport& tc = q.texel_consistency;
        const double owned = tc.owned_texels ? double(tc.owned_texels) : 1.0;
        std::snprintf(line, sizeof line,
                      "texel consistency: photos disagreed on %.1f%% of the texels; %llu texels took another photo "
                      "(a foreign occluder in the better one), %llu seen by one photo only (unverified)\n",
                      100.0 * double(tc.disagreement_texels) / owned, static_cast<unsigned long long>(tc.changed_texels),
                      static_cast<unsigned long long>(tc.unverified_texels));
        s += line;
    }
    if (q.seam_levelling_run) {
        const SeamLevellingReport& sl = q.seam_levelling;
        std::snprintf(line, sizeof line,
                      "seam levelling: colour RMS across seams %.1f -> %.1f -> %.1f levels (%zu seam edges levelled, "
                      "%zu creases left alone)\n",
                      sl.rms_before, sl.rms_after_global, sl.rms_after_local, sl.seam_edges, sl.crease_edges);
        s += line;
    }
    std::string stages;
    for (const StageTiming& st : r.stages)
        stages += cat(stages.empty() ? "" : ", ", st.name, " ", static_cast<long>(st.wall_ms + 0.5),
                      st.overlapped ? " overlapped" : "");
    std::snprintf(line, sizeof line, "time: %.0f ms (%s ms), peak memory %.0f MB\n", r.total_ms, stages.c_str(),
                  r.peak_memory_mb);
    s += line;
    return s;
}

}  // namespace vktex
