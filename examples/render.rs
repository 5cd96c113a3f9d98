//! Draws final.png from a particles-<k>.csv (x_um, y_um, state): `render CSV R_UM R_P_UM OUT.png`.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let text = std::fs::read_to_string(&a[1]).unwrap();
    let (mut p, mut s) = (Vec::new(), Vec::new());
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        p.push(glam::DVec2::new(
            f[0].parse().unwrap(),
            f[1].parse().unwrap(),
        ));
        s.push(match f[2] {
            "green" => deposit::model::components::ColourState::Green,
            "yellow" => deposit::model::components::ColourState::Yellow,
            "black" => deposit::model::components::ColourState::Black,
            _ => deposit::model::components::ColourState::Red,
        });
    }
    let st = deposit::io::plot::Structure {
        positions: &p,
        states: &s,
        contact_radius_um: a[2].parse().unwrap(),
        particle_radius_um: a[3].parse().unwrap(),
        title: "test".into(),
        pixels_per_contact_radius: 1200.0,
    };
    st.write_png(std::path::Path::new(&a[4])).unwrap();
}
