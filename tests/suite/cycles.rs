//! The standard drive cycles shipped in data/cycles/: each reproduces the duration and
//! distance its README states, and a cycle CSV with a gap, non-monotone time, a negative or
//! NaN speed, or a grade is refused with the file and the line (numbered from 1).

use tcvt::vehicle::profile::CYCLES;
use tcvt::vehicle::Profile;

/// (name, duration [s], distance [km] to the README's three decimals, top speed [km/h] to one).
const README: [(&str, f64, f64, f64); 4] = [
    ("wltc_3b", 1800.0, 23.266, 131.3),
    ("udds", 1369.0, 11.990, 91.3),
    ("hwfet", 765.0, 16.507, 96.4),
    ("us06", 600.0, 12.888, 129.2),
];

#[test]
fn each_cycle_has_the_duration_distance_and_top_speed_of_its_readme() {
    let readme = std::fs::read_to_string("data/cycles/README.md").expect("data/cycles/README.md");
    assert_eq!(CYCLES.len(), README.len());
    for (name, duration, km, top_kmh) in README {
        let p = Profile::cycle(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(p.duration(), duration, "{name}: duration");
        let d = p.distance().unwrap() / 1000.0;
        assert!((d - km).abs() <= 0.0005, "{name}: {d} km vs README {km} km");
        let Profile::Table { times, speeds } = &p else {
            panic!("{name}: a cycle is a table")
        };
        assert!(times.windows(2).all(|w| w[1] - w[0] == 1.0), "{name}: 1 Hz");
        let top = speeds.iter().fold(0.0f64, |a, &v| a.max(v)) * 3.6;
        assert!(
            (top - top_kmh).abs() <= 0.05,
            "{name}: top {top} km/h vs {top_kmh}"
        );
        // The table in the README names the file and the figures the test holds.
        let row = format!("| `{name}.csv` |");
        assert!(readme.contains(&row), "README has no row {row}");
        assert!(readme.contains(&format!("{km:.3} km")), "README: {km} km");
    }
}

#[test]
fn an_unknown_cycle_names_the_allowed_ones() {
    let e = Profile::cycle("nedc").unwrap_err().to_string();
    assert!(
        e.contains("nedc") && e.contains("wltc_3b") && e.contains("us06"),
        "{e}"
    );
}

#[test]
fn bad_cycle_csv_is_refused_with_file_and_line() {
    let head = "cycSecs,cycMps,cycGrade,cycRoadType\n0,0,0,0\n1,0.5,0,0\n";
    let cases = [
        // A gap: an empty speed field, a missing field.
        (format!("{head}2,,0,0\n"), "c.csv:4:", "cycMps"),
        (format!("{head}2,1.0,0\n"), "c.csv:4:", "gap"),
        // Non-monotone and repeated time.
        (
            format!("{head}3,1.0,0,0\n2,1.5,0,0\n"),
            "c.csv:5:",
            "increase strictly",
        ),
        (format!("{head}1,1.0,0,0\n"), "c.csv:4:", "increase strictly"),
        // Negative and NaN speed.
        (format!("{head}2,-0.1,0,0\n"), "c.csv:4:", "allowed range"),
        (format!("{head}2,NaN,0,0\n"), "c.csv:4:", "allowed range"),
        // A grade the model does not have.
        (format!("{head}2,1.0,0.02,0\n"), "c.csv:4:", "grade"),
        // Both spellings of one column.
        ("cycSecs,time_s,cycMps\n0,0,0\n".to_string(), "c.csv:1:", "both"),
    ];
    for (text, at, why) in cases {
        let e = Profile::from_csv_str(&text, "c.csv")
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(e.contains(at) && e.contains(why), "{text:?}: {e}");
    }
}

#[test]
fn a_cycle_file_on_disk_reads_as_the_embedded_one() {
    for (name, file, _) in CYCLES {
        let disk = Profile::from_csv(std::path::Path::new(file)).unwrap();
        assert_eq!(disk, Profile::cycle(name).unwrap(), "{name}");
    }
}
