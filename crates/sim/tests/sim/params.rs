//! Parameters: defaults of Table I, YAML, `--set`, validation messages.

use uav_isac_sim::{Error, SystemParams};

#[test]
fn defaults_are_table_one() {
    let p = SystemParams::default();
    assert_eq!(
        (p.k_users, p.n_slots, p.mx, p.my, p.n_pulses),
        (6, 60, 4, 4, 32)
    );
    assert_eq!(
        (p.slot_s, p.uav_speed_max_mps, p.altitude_m),
        (1.0, 20.0, 50.0)
    );
    assert_eq!(
        (p.carrier_hz, p.p_max_dbm, p.g_elem_dbi, p.g_user_dbi),
        (2e9, 20.0, 3.0, 0.0)
    );
    assert_eq!(
        (p.noise_dbm, p.gamma_th_db, p.rcs_m2, p.temperature_k),
        (-90.0, 10.0, 1.0, 290.0)
    );
    assert_eq!(
        (p.bandwidth_hz, p.noise_figure_db, p.sigma_req_m, p.q0_sq),
        (100e6, 20.0, 1.0, 0.25)
    );
    assert_eq!((p.target_speed_max_mps, p.area_m), (15.0, 1600.0));
    assert_eq!(
        (p.target_start_m, p.target_end_m, p.uav_start_std_m),
        ([350.0, 350.0], [1150.0, 1150.0], 10.0)
    );
    let d = p.derived();
    assert!((d.p_max_w - 0.1).abs() < 1e-15 && (d.noise_w - 1e-12).abs() < 1e-25);
    assert_eq!(d.m_elems, 16);
}

#[test]
fn yaml_round_trip_and_partial_files() {
    let p = SystemParams {
        k_users: 9,
        users_m: None,
        gamma_th_db: 5.0,
        ..SystemParams::default()
    };
    assert_eq!(
        SystemParams::from_yaml_str(&p.to_yaml(), "x.yaml").unwrap(),
        p
    );
    let q = SystemParams::from_yaml_str("mx: 6\nmy: 6\n", "part.yaml").unwrap();
    assert_eq!((q.mx, q.my, q.k_users), (6, 6, 6));
}

#[test]
fn set_overrides_and_lists() {
    let p = SystemParams::default()
        .with_overrides(&[
            "k_users=2",
            "users_m=[[1, 2], [3, 4]]",
            "sigma_req_m = 0.5",
            "kf_init=cold",
        ])
        .unwrap();
    assert_eq!(p.k_users, 2);
    assert_eq!(p.users_m, Some(vec![[1.0, 2.0], [3.0, 4.0]]));
    assert_eq!(p.sigma_req_m, 0.5);
}

fn err_of(sets: &[&str]) -> String {
    SystemParams::default()
        .with_overrides(sets)
        .unwrap_err()
        .to_string()
}

#[test]
fn invalid_values_name_the_parameter_and_range() {
    for (set, name, range) in [
        ("k_users=0", "k_users", "1..=64"),
        ("mx=0", "mx", "1..=32"),
        ("my=33", "my", "1..=32"),
        ("n_slots=1", "n_slots", "2..=100000"),
        ("sigma_req_m=0", "sigma_req_m", "> 0"),
        ("sigma_req_m=-1", "sigma_req_m", "> 0"),
        ("bandwidth_hz=-1e6", "bandwidth_hz", "> 0"),
        ("slot_s=.nan", "slot_s", "> 0"),
        ("target_end_m=[2000, 10]", "target_end_m", "[0, area_m"),
        ("users_m=[[1, 2]]", "users_m", "k_users = 6"),
    ] {
        let e = err_of(&[set]);
        assert!(e.contains(name) && e.contains(range), "{set}: {e}");
    }
}

#[test]
fn unknown_and_malformed_overrides() {
    let e = SystemParams::default()
        .with_overrides(&["k_user=3"])
        .unwrap_err();
    assert!(matches!(e, Error::UnknownParam { .. }));
    assert!(e.to_string().contains("k_user") && e.to_string().contains("k_users"));
    let e = err_of(&["k_users=abc"]);
    assert!(e.contains("k_users") && e.contains("abc"), "{e}");
    let e = err_of(&["k_users"]);
    assert!(e.contains("name=value"), "{e}");
    let e = err_of(&["kf_init=warm"]);
    assert!(e.contains("kf_init") && e.contains("locked"), "{e}");
}

#[test]
fn yaml_errors_name_file_and_line() {
    let e = SystemParams::from_yaml_str("mx: 4\nbogus: 1\n", "my.yaml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("my.yaml") && e.contains("bogus") && e.contains("line 2"),
        "{e}"
    );
    let e = SystemParams::from_yaml_str("k_users: 0\n", "zero.yaml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("k_users") && e.contains("1..=64"), "{e}");
}

#[test]
fn annotated_yaml_lists_every_parameter_with_units() {
    let text = SystemParams::default().to_annotated_yaml();
    for (name, unit, _) in uav_isac_sim::params::PARAM_DOCS {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{name}:")))
            .unwrap();
        assert!(line.contains(&format!("[{unit}]")), "{line}");
    }
    // The annotated form parses back to the same parameters.
    assert_eq!(
        SystemParams::from_yaml_str(&text, "-").unwrap(),
        SystemParams::default()
    );
}
