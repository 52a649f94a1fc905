//! Times the generation of trains of 1 to 12 cars (`benchmarks::train`),
//! prints the table of BENCHMARKS.md (ratios to the single car, the fitted
//! growth exponent) and draws it: `train_scaling_plot OUT.svg [REPEAT]`.

use plotters::prelude::*;

fn main() -> std::process::ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(out) = args.next() else {
        eprintln!("usage: train_scaling_plot OUT.svg [REPEAT]");
        return std::process::ExitCode::FAILURE;
    };
    let repeat = args.next().and_then(|r| r.parse().ok()).unwrap_or(3);
    match run(&out, repeat) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(out: &str, repeat: usize) -> Result<(), String> {
    let rows = benchmarks::train::time_generation(&benchmarks::train::CAR_COUNTS, repeat)?;
    let base = rows.first().ok_or("no trains")?;
    println!("| cars | bodies | DOF | tyres | generated lines | generation, processor (s) | wall (s) | ratio to 1 car | ratio if linear |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.2} | {} |",
            r.cars,
            3 * r.cars,
            15 * r.cars,
            20 * r.cars,
            r.lines,
            r.seconds,
            r.wall,
            r.seconds / base.seconds,
            r.cars
        );
    }
    let p = benchmarks::train::growth_exponent(&rows);
    println!("growth exponent: {p:.2}");
    let max_bodies = 3.0 * rows.iter().map(|r| r.cars).max().unwrap_or(1) as f64;
    let max_t = rows.iter().map(|r| r.seconds).fold(0.0, f64::max);
    let root = SVGBackend::new(out, (640, 420)).into_drawing_area();
    let e = |e: &dyn std::fmt::Display| e.to_string();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Generation of all four models of a train (exponent {p:.2})"),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(0.0..max_bodies * 1.05, 0.0..max_t * 1.15)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("bodies (3 per car)")
        .y_desc("processor seconds")
        .draw()
        .map_err(|x| e(&x))?;
    let measured: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (3.0 * r.cars as f64, r.seconds))
        .collect();
    chart
        .draw_series(LineSeries::new(measured.clone(), &BLUE))
        .map_err(|x| e(&x))?
        .label("measured")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLUE));
    chart
        .draw_series(measured.iter().map(|&p| Circle::new(p, 3, BLUE.filled())))
        .map_err(|x| e(&x))?;
    let linear: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (3.0 * r.cars as f64, base.seconds * r.cars as f64))
        .collect();
    chart
        .draw_series(LineSeries::new(linear, &RED))
        .map_err(|x| e(&x))?
        .label("linear from one car")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], RED));
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
