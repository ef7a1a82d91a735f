//! A user's own trajectories in Parquet (the txt and csv loaders are tested beside the code).

use aniso::analysis::trajectories::{load_trajectory, LoadOptions};
use aniso::table::{write_parquet, Column, Table};

fn options() -> LoadOptions {
    LoadOptions {
        n_samples: 200,
        bin_rate_hz: 100.0,
        sample_rate_hz: Some(100.0),
    }
}

#[test]
fn parquet_recordings_load_their_last_200_rows() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("reach.parquet");
    let n = 250;
    let x: Vec<f64> = (0..n).map(|i| 0.3 + 0.001 * i as f64).collect();
    let t = Table::new()
        .with(
            "t_s",
            Column::F64((0..n).map(|i| i as f64 / 100.0).collect()),
        )
        .with("x_m", Column::F64(x.clone()))
        .with("y_m", Column::F64(vec![0.6; n]))
        .with("z_m", Column::F64(vec![0.1; n]));
    write_parquet(&p, &t, &[]).unwrap();
    let traj = load_trajectory(&p, &options()).unwrap();
    assert_eq!(traj.len(), 200);
    assert_eq!(traj.xyz_m[0], x[50..].to_vec());
    assert_eq!(traj.name, "reach");
}

#[test]
fn bad_parquet_recordings_name_the_file_and_problem() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing_z.parquet");
    let t = Table::new()
        .with("x_m", Column::F64(vec![0.0; 300]))
        .with("y_m", Column::F64(vec![0.0; 300]));
    write_parquet(&missing, &t, &[]).unwrap();
    let e = format!("{:#}", load_trajectory(&missing, &options()).unwrap_err());
    assert!(e.contains("missing_z.parquet") && e.contains("z_m"), "{e}");

    let nan = dir.path().join("nan.parquet");
    let mut x = vec![0.0; 300];
    x[17] = f64::NAN;
    let t = Table::new()
        .with("x_m", Column::F64(x))
        .with("y_m", Column::F64(vec![0.0; 300]))
        .with("z_m", Column::F64(vec![0.0; 300]));
    write_parquet(&nan, &t, &[]).unwrap();
    let e = format!("{:#}", load_trajectory(&nan, &options()).unwrap_err());
    assert!(e.contains("nan.parquet") && e.contains("row 17"), "{e}");

    let short = dir.path().join("short.parquet");
    let t = Table::new()
        .with("x_m", Column::F64(vec![0.0; 150]))
        .with("y_m", Column::F64(vec![0.0; 150]))
        .with("z_m", Column::F64(vec![0.0; 150]));
    write_parquet(&short, &t, &[]).unwrap();
    let e = format!("{:#}", load_trajectory(&short, &options()).unwrap_err());
    assert!(e.contains("short.parquet") && e.contains("150"), "{e}");
}
