//! The text printed by `burnish plan`: the comparison table, coloured on a terminal, plain otherwise.

use std::fmt::Write as _;

use burnish::Real;
use burnish::experiment::findings::{
    compares_with_paper, drive_assumptions, energy_ratio, energy_statement, paper_energy,
};
use burnish::experiment::summary::Summary;
use burnish::experiment::{EnergyPlan, MethodKind, Plan};

/// ANSI styling, or none.
struct Style(bool);

impl Style {
    fn bold(&self, s: &str) -> String {
        if self.0 {
            format!("\x1b[1m{s}\x1b[0m")
        } else {
            s.to_string()
        }
    }
    fn dim(&self, s: &str) -> String {
        if self.0 {
            format!("\x1b[2m{s}\x1b[0m")
        } else {
            s.to_string()
        }
    }
    fn method(&self, kind: MethodKind, s: &str) -> String {
        if !self.0 {
            return s.to_string();
        }
        let code = match kind {
            MethodKind::Linear => "33",
            MethodKind::Lspb => "32",
            MethodKind::Quintic => "31",
            MethodKind::BSpline => "34",
            MethodKind::Cartesian => "37",
        };
        format!("\x1b[{code}m{s}\x1b[0m")
    }
    fn flag(&self, bad: bool, s: &str) -> String {
        if self.0 && bad {
            format!("\x1b[31m{s}\x1b[0m")
        } else {
            s.to_string()
        }
    }
}

/// The text summary of a plan run.
pub fn text_summary(r: &Plan, summary: &Summary, color: bool) -> String {
    let st = Style(color);
    let mut s = String::new();
    let n = &r.nodes;
    let _ = writeln!(s, "{}     {}", st.bold("robot"), r.setup.robot.name());
    let _ = writeln!(s, "{}      {}", st.bold("path"), r.setup.path.describe());
    let _ = writeln!(
        s,
        "{}    {:.3} s, {} nodes {:.4} s apart, worst Jacobian condition {:.1} (node {})",
        st.bold("timing"),
        r.setup.timing.duration(),
        n.len(),
        n.get(1).map_or(0.0, |x| x.t - n[0].t),
        summary.nodes.max_condition_number,
        summary.nodes.max_condition_node
    );
    if let Some(lt) = &summary.timing {
        write_limit_timing(&mut s, lt);
    }
    let _ = writeln!(s);
    let header = format!(
        "{:<26} {:>10} {:>11} {:>11} {:>9} {:>5} {:>17} {:>8}",
        "method",
        "max|qdd|",
        "max|qddd|",
        "sq. jerk",
        "sawtooth",
        "cont",
        "TCP dev max/rms",
        "limits"
    );
    let units = format!(
        "{:<26} {:>10} {:>11} {:>11} {:>9} {:>5} {:>17} {:>8}",
        "", "deg/s2", "deg/s3", "rad2/s5", "reversals", "", "mm", "violated"
    );
    let _ = writeln!(s, "{}", st.bold(&header));
    let _ = writeln!(s, "{}", st.dim(&units));
    for m in &r.methods {
        let rt = &m.rates;
        let label = format!("{:<26}", m.kind().label());
        let _ = writeln!(
            s,
            "{} {:>10.4} {:>11.3} {:>11.3e} {:>9} {:>5} {:>17} {:>8}",
            st.method(m.kind(), &label),
            rt.max_abs_qdd.max().to_degrees(),
            rt.max_abs_qddd.max().to_degrees(),
            rt.squared_jerk_total(),
            rt.sawtooth_total(),
            m.continuity
                .as_ref()
                .map_or("exact".into(), |c| format!("C{}", c.class.max(0))),
            format!(
                "{:.4}/{:.4}",
                m.deviation.sync_max_m * 1e3,
                m.deviation.sync_rms_m * 1e3
            ),
            st.flag(
                !m.violations.is_empty(),
                &format!("{:>8}", m.violations.len())
            )
        );
    }
    if r.methods.iter().any(|m| m.energy.is_some()) {
        let _ = writeln!(s);
        // The paper's columns only where the run is the paper's setting (findings::compares_with_paper).
        let with_paper = compares_with_paper(r);
        let mut head = format!(
            "{:<26} {:>11} {:>11} {:>8}",
            "energy (drive train assumed)", "energy [J]", "peak [W]", "ratio"
        );
        if with_paper {
            let _ = write!(head, "   {:>14} {:>8}", "paper (\"Wh\")", "ratio");
        }
        let _ = writeln!(s, "{}", st.bold(&head));
        for m in r.methods.iter().filter(|m| m.energy.is_some()) {
            let e = m.energy.as_ref().map_or(0.0, |e| e.energy_j);
            let p = m.energy.as_ref().map_or(0.0, |e| e.peak_power_w);
            let paper = paper_energy(r, m.kind());
            let label = format!("{:<26}", m.kind().label());
            let _ = write!(
                s,
                "{} {:>11.2} {:>11.2} {:>8}",
                st.method(m.kind(), &label),
                e,
                p,
                energy_ratio(r, m.kind()).map_or("-".into(), |x: Real| format!("{x:.3}")),
            );
            if with_paper {
                let _ = write!(
                    s,
                    "   {:>14} {:>8}",
                    paper.map_or("-".into(), |p| format!("{:.2}", p.1)),
                    paper.map_or("-".into(), |p| format!("{:.3}", p.2)),
                );
            }
            let _ = writeln!(s);
        }
        if let Some(text) = energy_statement(r) {
            let _ = writeln!(s);
            for line in wrap(&text, 100) {
                let _ = writeln!(s, "{line}");
            }
        }
        let _ = writeln!(s);
        for (i, line) in drive_assumptions(r).iter().enumerate() {
            let text = if i == 0 { st.bold(line) } else { st.dim(line) };
            let _ = writeln!(s, "{text}");
        }
    }
    if let Some(removal) = &r.removal {
        let _ = writeln!(s);
        let head = format!(
            "{:<26} {:>14} {:>13} {:>10}",
            "removal ([process])", "mean [um]", "PV/mean [%]", "coverage"
        );
        let head = if r.setup.schedule.is_some() {
            format!("{head} {:>18}", "residual RMS [um]")
        } else {
            head
        };
        let _ = writeln!(s, "{}", st.bold(&head));
        for (m, rm) in r.methods.iter().zip(removal) {
            let u = &rm.summary.uniformity;
            let label = format!("{:<26}", m.kind().label());
            let residual = rm
                .summary
                .residual
                .as_ref()
                .map(|x| format!(" {:>18.4}", x.rms_um))
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "{} {:>14.4} {:>13.1} {:>9.1}%{residual}",
                st.method(m.kind(), &label),
                u.mean_um,
                u.pv_over_mean_percent,
                u.coverage * 100.0
            );
        }
    }
    if let Some(sched) = &r.setup.schedule {
        let x = &sched.summary;
        let p = &x.planned;
        let target = if x.target == "uniform" {
            format!("uniform {:.4} um", p.target_mean_um)
        } else {
            format!(
                "{} (RMS {:.4} um about its mean)",
                x.target, p.target_rms_um
            )
        };
        let _ = writeln!(s);
        let _ = writeln!(s, "{}", st.bold(&format!("feed schedule: target {target}")));
        let _ = writeln!(
            s,
            "  {} nodes {:.2} mm apart; feed {:.2} to {:.2} mm/s within [{}, {}] mm/s",
            x.nodes,
            x.node_spacing_mm,
            p.feed_range_mm_s[0],
            p.feed_range_mm_s[1],
            x.feed_bounds_mm_s[0],
            x.feed_bounds_mm_s[1]
        );
        let _ = writeln!(
            s,
            "  planned residual RMS about its mean {:.4} um at the best constant feed -> {:.4} um scheduled ({} iterations)",
            p.rms_before_um,
            p.rms_after_um.last().copied().unwrap_or(p.rms_before_um),
            p.iterations
        );
        let slow = r
            .setup
            .limit_timing
            .as_ref()
            .map_or(0, |t| t.slowdowns.len());
        let _ = writeln!(
            s,
            "  duration {:.2} s unscheduled -> {:.2} s following the schedule; {slow} zone(s) below it where a limit binds",
            x.unscheduled_duration_s, x.scheduled_duration_s
        );
    }
    if let EnergyPlan::Skipped(why) = &r.setup.energy {
        let _ = writeln!(s);
        let _ = writeln!(s, "{}", st.dim(&format!("energy not computed: {why}")));
    }
    let violating = r.violating_methods();
    if !violating.is_empty() {
        let _ = writeln!(s);
        for m in r.methods.iter().filter(|m| !m.violations.is_empty()) {
            let worst = m.violations.iter().max_by(|a, b| {
                (a.value.abs() / a.limit.abs()).total_cmp(&(b.value.abs() / b.limit.abs()))
            });
            if let Some(v) = worst {
                let _ = writeln!(
                    s,
                    "{}",
                    st.flag(
                        true,
                        &format!(
                            "{}: {} limit violation(s); worst: joint {} {} {:.4} {} at t = {:.3} s (limit {:.4})",
                            m.kind().label(),
                            m.violations.len(),
                            v.joint,
                            v.kind.name(),
                            v.value.to_degrees(),
                            v.kind.unit_deg(),
                            v.t,
                            v.limit.to_degrees()
                        )
                    )
                );
            }
        }
    }
    let _ = writeln!(s);
    s
}

/// Greedy word wrap.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// The limit-aware timing's lines: the law, the certificate and every slowdown zone.
fn write_limit_timing(s: &mut String, lt: &burnish::experiment::config::LimitTiming) {
    let law = match lt.feed_mm_s {
        Some(f) => format!("feed {f:.1} mm/s"),
        None => "time-optimal".to_string(),
    };
    let worst = lt.certificate.max_ratio();
    let _ = writeln!(
        s,
        "          {law} within the limits ({}), {} grid points; every limit checked every {:.0} ms, worst at {:.6} of its limit",
        lt.limits_source,
        lt.gridpoints,
        lt.certificate.period_s * 1e3,
        worst
    );
    if let Some(p) = lt.jerk_penalty {
        let _ = writeln!(
            s,
            "          the jerk limit costs {:.2} % of duration",
            p * 1e2
        );
    }
    let kind = |k: burnish::timing::topp::LimitKind| {
        serde_json::to_value(k)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default()
    };
    let zones = &lt.slowdowns;
    let _ = writeln!(
        s,
        "          {} slowdown zone(s){}",
        zones.len(),
        if zones.is_empty() { "" } else { ":" }
    );
    const SHOWN: usize = 12;
    for z in zones.iter().take(SHOWN) {
        let who = match z.joint {
            Some(j) => format!("joint {j} {}", kind(z.limit)),
            None => kind(z.limit),
        };
        let _ = writeln!(
            s,
            "            {:>9.2} to {:>9.2} mm: lowest {:.2} mm/s at {:.2} mm ({who})",
            z.s_start * 1e3,
            z.s_end * 1e3,
            z.lowest_speed * 1e3,
            z.s_lowest * 1e3
        );
    }
    if zones.len() > SHOWN {
        let _ = writeln!(
            s,
            "            ... {} more in summary.json (timing.slowdowns)",
            zones.len() - SHOWN
        );
    }
}
