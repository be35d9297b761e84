//! Typed parameters from a checked [`ParamSet`], one group at a time, with
//! the checks that involve more than one key (each error names the key,
//! its value and what is allowed).

use super::*;

impl Params {
    /// The typed, cross-checked parameters of a set whose every key was
    /// checked against the schema.
    pub fn from_set(set: &ParamSet) -> Result<Params, ParamError> {
        let string = string(set)?;
        let well = well(set, &string)?;
        let hinge_damping = hinge_damping(set)?;
        let gravity = if set.bool("gravity.enabled") {
            set.f64("gravity.acceleration")
        } else {
            0.0
        };
        let mud = mud(set)?;
        let top = top(set)?;
        let top_drive = top_drive(set, &top)?;
        let drawworks = drawworks(set, &top)?;
        let sensors = sensors(set);
        let downhole = downhole(set, &string)?;
        let bit = bit(set, &string)?;
        let rock = rock(set)?;
        let stabilizers = stabilizers(set, &string)?;
        stabilizers_in_hole(&stabilizers, &string, &well)?;
        let simulation = numerics(set)?;
        let vard = vard(set, &string, &simulation)?;
        let loads = loads(set, &string)?;
        let incidents = incidents(set, &string)?;
        let initial = initial(set)?;
        let node = node(set)?;
        Ok(Params {
            string,
            well,
            hinge_damping,
            gravity,
            mud,
            top,
            top_drive,
            drawworks,
            sensors,
            downhole,
            bit,
            rock,
            stabilizers,
            vard,
            loads,
            incidents,
            initial,
            simulation,
            node,
        })
    }
}

/// The string: one section from the `string.*` keys, or the sections of
/// `string.sections`, with the length and body count they add up to.
fn string(set: &ParamSet) -> Result<StringParams, ParamError> {
    let names = members(set, &spec::SECTIONS)?;
    if names.is_empty() {
        return one_section(set);
    }
    // With sections, the one-section keys would be silently ignored.
    for key in ONE_SECTION_KEYS {
        if set.given(key).is_some() {
            return Err(ParamError::Invalid {
                key: key.to_string(),
                value: set.value(key).to_string(),
                reason: "is the one-section shorthand; with string.sections each section has its own (string.sections.<name>.*)".into(),
            });
        }
    }
    let sections = names
        .iter()
        .map(|name| section(set, name))
        .collect::<Result<Vec<_>, _>>()?;
    let length: f64 = sections.iter().map(|s| s.length).sum();
    let segments: usize = sections.iter().map(|s| s.segments).sum();
    for (key, given, derived) in [
        (
            "string.length",
            set.given("string.length"),
            Value::Float(length),
        ),
        (
            "string.segments",
            set.given("string.segments"),
            Value::Int(segments as i64),
        ),
    ] {
        if let Some(v) = given {
            let agrees = match (v, &derived) {
                (Value::Float(a), Value::Float(b)) => (a - b).abs() <= 1e-9 * b.abs(),
                (a, b) => a == b,
            };
            if !agrees {
                return Err(ParamError::Invalid {
                    key: key.into(),
                    value: v.to_string(),
                    reason: format!(
                        "the sections {names:?} add up to {derived}; leave it out or give that"
                    ),
                });
            }
        }
    }
    let max = match source::lookup("string.segments")?.kind {
        spec::Kind::Int { max, .. } => max as usize,
        _ => usize::MAX,
    };
    if segments > max {
        return Err(ParamError::Invalid {
            key: "string.sections.names".into(),
            value: set.value("string.sections.names").to_string(),
            reason: format!(
                "the sections make {segments} bodies, more than the {max} the model carries; lengthen their segment_length"
            ),
        });
    }
    Ok(StringParams {
        length,
        segments,
        sections,
    })
}

/// The keys of the one-section shorthand (string.length and
/// string.segments may be given beside sections if they agree).
const ONE_SECTION_KEYS: [&str; 6] = [
    "string.outer_diameter",
    "string.inner_diameter",
    "string.density",
    "string.youngs_modulus",
    "string.poisson_ratio",
    "string.shear_modulus",
];

/// The thesis's form: one section from the `string.*` keys.
fn one_section(set: &ParamSet) -> Result<StringParams, ParamError> {
    let length = set.f64("string.length");
    let segments = set.i64("string.segments") as usize;
    let section = SectionParams {
        name: "string".into(),
        kind: SectionKind::Collar,
        length,
        segments,
        outer_diameter: set.f64("string.outer_diameter"),
        inner_diameter: set.f64("string.inner_diameter"),
        tool_joint_diameter: None,
        mass_per_length: None,
        density: set.f64("string.density"),
        youngs_modulus: set.f64("string.youngs_modulus"),
        poisson_ratio: set.f64("string.poisson_ratio"),
        shear_modulus: Some(set.f64("string.shear_modulus")).filter(|g| *g > 0.0),
    };
    check_tube(&section, "string.")?;
    Ok(StringParams {
        length,
        segments,
        sections: vec![section],
    })
}

/// One section of `string.sections`.
fn section(set: &ParamSet, name: &str) -> Result<SectionParams, ParamError> {
    let prefix = format!("string.sections.{name}.");
    let k = |f: &str| format!("{prefix}{f}");
    let length = set.f64(&k("length"));
    let segment_length = set.f64(&k("segment_length"));
    if segment_length > length {
        return Err(invalid(
            &k("segment_length"),
            segment_length,
            format!(
                "is longer than its section ({} = {length:?} m)",
                k("length")
            ),
        ));
    }
    let kinds: Vec<(&str, SectionKind)> = spec::SECTION_KINDS
        .iter()
        .map(|&n| (n, SectionKind::from_name(n)))
        .collect();
    let positive = |x: f64| Some(x).filter(|x| *x > 0.0);
    let section = SectionParams {
        name: name.to_string(),
        kind: set.choice(&k("kind"), &kinds),
        length,
        segments: ((length / segment_length).round() as usize).max(1),
        outer_diameter: set.f64(&k("outer_diameter")),
        inner_diameter: set.f64(&k("inner_diameter")),
        tool_joint_diameter: positive(set.f64(&k("tool_joint_diameter"))),
        mass_per_length: positive(set.f64(&k("mass_per_length"))),
        density: set.f64(&k("density")),
        youngs_modulus: set.f64(&k("youngs_modulus")),
        poisson_ratio: set.f64(&k("poisson_ratio")),
        shear_modulus: positive(set.f64(&k("shear_modulus"))),
    };
    check_tube(&section, &prefix)?;
    Ok(section)
}

/// The checks of one tube: bore below the outer diameter, tool joints not
/// smaller than the tube, adjusted mass not below the tube's.
fn check_tube(s: &SectionParams, prefix: &str) -> Result<(), ParamError> {
    if s.inner_diameter >= s.outer_diameter {
        return Err(invalid(
            &format!("{prefix}inner_diameter"),
            s.inner_diameter,
            format!(
                "must be smaller than {prefix}outer_diameter = {:?}",
                s.outer_diameter
            ),
        ));
    }
    if let Some(tj) = s.tool_joint_diameter {
        if tj < s.outer_diameter {
            return Err(invalid(
                &format!("{prefix}tool_joint_diameter"),
                tj,
                format!(
                    "must be 0 (none) or at least {prefix}outer_diameter = {:?}",
                    s.outer_diameter
                ),
            ));
        }
    }
    if let Some(m) = s.mass_per_length {
        let tube = s.density * std::f64::consts::PI / 4.0
            * (s.outer_diameter.powi(2) - s.inner_diameter.powi(2));
        if m < tube * (1.0 - 1e-9) {
            return Err(invalid(
                &format!("{prefix}mass_per_length"),
                m,
                format!("must be 0 (the tube's) or at least the tube's own {tube:.3} kg/m"),
            ));
        }
    }
    Ok(())
}

/// The well: the survey's stations (three lists of one length) as a
/// minimum-curvature axis, the hole's intervals, and a hole that is larger
/// than the string wherever the string is.
fn well(set: &ParamSet, string: &StringParams) -> Result<Well, ParamError> {
    let md = set.f64_list("well.survey.md");
    let inc = set.f64_list("well.survey.inclination");
    let azi = set.f64_list("well.survey.azimuth");
    for (key, list) in [
        ("well.survey.inclination", &inc),
        ("well.survey.azimuth", &azi),
    ] {
        if list.len() != md.len() {
            return Err(ParamError::Invalid {
                key: key.into(),
                value: Value::FloatList(list.clone()).to_string(),
                reason: format!(
                    "has {} values for the {} stations of well.survey.md",
                    list.len(),
                    md.len()
                ),
            });
        }
    }
    let survey = if md.is_empty() {
        crate::well::Survey::vertical()
    } else {
        let stations = md
            .iter()
            .zip(&inc)
            .zip(&azi)
            .map(|((&md, &i), &a)| crate::well::Station {
                md,
                inclination: i.to_radians(),
                azimuth: a.to_radians(),
            })
            .collect();
        crate::well::Survey::new(stations, set.f64("well.max_dogleg_severity")).map_err(|e| {
            ParamError::Invalid {
                key: "well.survey.md".into(),
                value: Value::FloatList(md.clone()).to_string(),
                reason: e.to_string(),
            }
        })?
    };
    let bottoms = set.f64_list("well.hole.bottoms");
    let diameters = set.f64_list("well.hole.diameters");
    if diameters.len() != bottoms.len() + 1 {
        return Err(ParamError::Invalid {
            key: "well.hole.diameters".into(),
            value: Value::FloatList(diameters).to_string(),
            reason: format!(
                "needs one diameter more than well.hole.bottoms has depths ({}): one per interval, the last reaching on",
                bottoms.len()
            ),
        });
    }
    if bottoms.windows(2).any(|w| w[1] <= w[0]) {
        return Err(ParamError::Invalid {
            key: "well.hole.bottoms".into(),
            value: Value::FloatList(bottoms).to_string(),
            reason: "depths must be strictly increasing".into(),
        });
    }
    let hole = crate::well::Hole { bottoms, diameters };
    let mut top = 0.0;
    for s in &string.sections {
        let contact = s.contact_diameter();
        let smallest = hole.smallest(top, top + s.length);
        if contact >= smallest {
            return Err(ParamError::Invalid {
                key: "well.hole.diameters".into(),
                value: Value::FloatList(hole.diameters.clone()).to_string(),
                reason: format!(
                    "the hole ({smallest:?} m) is not larger than section `{}` ({contact:?} m across its {}) between {top:?} and {:?} m",
                    s.name,
                    if s.tool_joint_diameter.is_some() { "tool joints" } else { "tube" },
                    top + s.length
                ),
            });
        }
        top += s.length;
    }
    let friction = set.f64("well.friction");
    let wall = if set.bool("well.wall_contact") {
        chords_fit_the_hole(string, &survey, &hole)?;
        let stat = set.f64("well.static_friction");
        if stat != 0.0 && stat < friction {
            return Err(ParamError::Invalid {
                key: "well.static_friction".into(),
                value: Value::Float(stat).to_string(),
                reason: format!(
                    "is below the dynamic coefficient well.friction ({friction:?}): allowed are 0 (the same) or a value of at least it"
                ),
            });
        }
        Some(WallContact {
            stiffness: set.f64("well.wall_stiffness"),
            damping: set.f64("well.wall_damping"),
            friction: crate::model::FrictionLaw {
                dynamic: friction,
                static_: if stat == 0.0 { friction } else { stat },
                stribeck_velocity: set.f64("well.stribeck_velocity"),
                regularisation: set.f64("well.friction_velocity"),
            },
        })
    } else {
        None
    };
    Ok(Well {
        survey,
        hole,
        friction,
        wall,
    })
}

/// In a curved hole with wall contact, each body is laid as a chord of the
/// axis: its middle sits l^2 kappa / 8 inside the arc, and that must stay
/// within the body's clearance or the string starts through the wall. The
/// error names the section's segment_length and the longest that fits.
fn chords_fit_the_hole(
    string: &StringParams,
    survey: &crate::well::Survey,
    hole: &crate::well::Hole,
) -> Result<(), ParamError> {
    let mut top = 0.0;
    for s in &string.sections {
        let bottom = top + s.length;
        let body = s.length / s.segments as f64;
        let contact = s.contact_diameter();
        for (from, to, kappa) in survey.bends(top, bottom) {
            let sagitta = body * body * kappa / 8.0;
            let clearance = (hole.smallest(from, to) - contact) / 2.0;
            if kappa <= 0.0 || sagitta < clearance {
                continue;
            }
            let (key, value) = if string.sections.len() == 1 && s.name == "string" {
                ("string.segments".to_string(), Value::Int(s.segments as i64))
            } else {
                (
                    format!("string.sections.{}.segment_length", s.name),
                    Value::Float(body),
                )
            };
            let longest = (8.0 * clearance / kappa).sqrt();
            return Err(ParamError::Invalid {
                key,
                value: value.to_string(),
                reason: format!(
                    "makes {body:.3} m bodies of section `{}`, whose chords sit {sagitta:.4} m inside the hole's axis where it bends at {:.2} deg/30 m between {from:?} and {to:?} m, beyond the {clearance:.4} m clearance there: the string would start through the wall; allowed with well.wall_contact: bodies shorter than {longest:.2} m",
                    s.name,
                    kappa.to_degrees() * 30.0
                ),
            });
        }
        top = bottom;
    }
    Ok(())
}

/// How the hinge dampers are set.
fn hinge_damping(set: &ParamSet) -> Result<HingeDamping, ParamError> {
    let ratio = set.choice(
        "hinge_damping.mode",
        &[("ratio", true), ("coefficients", false)],
    );
    let hinge_damping = if ratio {
        HingeDamping::Ratio {
            axial: set.f64("hinge_damping.axial_ratio"),
            torsional: set.f64("hinge_damping.torsional_ratio"),
            lateral: set.f64("hinge_damping.lateral_ratio"),
            lateral_reference: set.f64("hinge_damping.lateral_reference_frequency"),
        }
    } else {
        HingeDamping::Coefficients {
            axial: set.f64("hinge_damping.axial_coefficient"),
            transverse: set.f64("hinge_damping.transverse_coefficient"),
            bending: set.f64("hinge_damping.bending_coefficient"),
            torsional: set.f64("hinge_damping.torsional_coefficient"),
        }
    };
    Ok(hinge_damping)
}

/// Mud: hydraulic forces and drag.
fn mud(set: &ParamSet) -> Result<Mud, ParamError> {
    let mud = Mud {
        hydraulic_forces: set.bool("mud.hydraulic_forces"),
        density: set.f64("mud.density"),
        pipe_length: set.f64("mud.pipe_length"),
        pipe_area: set.f64("mud.pipe_area"),
        lateral_drag: set.f64("mud.lateral_drag"),
        axial_drag: set.f64("mud.axial_drag"),
        torsional_drag: set.f64("mud.torsional_drag"),
    };
    Ok(mud)
}

/// The downhole sub, which must be on the string.
fn downhole(set: &ParamSet, string: &StringParams) -> Result<Downhole, ParamError> {
    let d = Downhole {
        enabled: set.bool("downhole.enabled"),
        distance_above_bit: set.f64("downhole.distance_above_bit"),
        rate: set.f64("downhole.rate"),
        telemetry_interval: set.f64("downhole.telemetry_interval"),
        telemetry_latency: set.f64("downhole.telemetry_latency"),
        acceleration_noise: set.f64("downhole.acceleration_noise"),
        speed_noise: set.f64("downhole.speed_noise"),
        bending_noise: set.f64("downhole.bending_noise"),
        wob_noise: set.f64("downhole.wob_noise"),
        tob_noise: set.f64("downhole.tob_noise"),
        telemetry_dropout: set.f64("downhole.telemetry_dropout"),
    };
    if d.distance_above_bit > string.length {
        return Err(invalid(
            "downhole.distance_above_bit",
            d.distance_above_bit,
            format!(
                "puts the sub above the top of the string (string.length = {:?} m)",
                string.length
            ),
        ));
    }
    Ok(d)
}

/// The surface sensors (every key checked by the schema alone).
fn sensors(set: &ParamSet) -> Sensors {
    let channel = |name: &str| SensorParams {
        rate: set.f64(&format!("sensors.{name}.rate")),
        time_constant: set.f64(&format!("sensors.{name}.time_constant")),
        resolution: set.f64(&format!("sensors.{name}.resolution")),
        noise: set.f64(&format!("sensors.{name}.noise")),
        dropout: set.f64(&format!("sensors.{name}.dropout")),
    };
    Sensors {
        enabled: set.bool("sensors.enabled"),
        seed: set.i64("sensors.seed").max(0) as u64,
        channels: Sensors::NAMES.map(channel),
    }
}

/// The top drive, which needs a driven top.
fn top_drive(set: &ParamSet, top: &Top) -> Result<TopDriveParams, ParamError> {
    let td = TopDriveParams {
        enabled: set.bool("top_drive.enabled"),
        motor_inertia: set.f64("top_drive.motor_inertia"),
        gear_ratio: set.f64("top_drive.gear_ratio"),
        quill_inertia: set.f64("top_drive.quill_inertia"),
        torque_time_constant: set.f64("top_drive.torque_time_constant"),
        controller: set.choice("top_drive.controller", &DriveController::NAMES),
        speed_setpoint: set.f64("top_drive.speed_setpoint"),
        max_speed: set.f64("top_drive.max_speed"),
        max_acceleration: set.f64("top_drive.max_acceleration"),
        stiff_bandwidth: set.f64("top_drive.stiff_bandwidth"),
        stiff_p: set.f64("top_drive.stiff_p"),
        stiff_i: set.f64("top_drive.stiff_i"),
        soft_p: set.f64("top_drive.soft_p"),
        soft_i: set.f64("top_drive.soft_i"),
        stick_slip_frequency: set.f64("top_drive.stick_slip_frequency"),
        soft_speed_damping: set.f64("top_drive.soft_speed_damping"),
        z_torque_time_constant: set.f64("top_drive.z_torque_time_constant"),
        stall_time: set.f64("top_drive.stall_time"),
        stall_speed: set.f64("top_drive.stall_speed"),
    };
    if td.enabled && top.torsional != TopTorsional::Driven {
        return Err(ParamError::Invalid {
            key: "top_drive.enabled".into(),
            value: "true".into(),
            reason: "needs top.torsional = driven (the drive turns the top of the string)".into(),
        });
    }
    if td.speed_setpoint.abs() > td.max_speed {
        return Err(invalid(
            "top_drive.speed_setpoint",
            td.speed_setpoint,
            format!(
                "exceeds the rated top_drive.max_speed = {:?} rad/s",
                td.max_speed
            ),
        ));
    }
    if td.enabled && td.inertia() <= 0.0 {
        return Err(invalid(
            "top_drive.quill_inertia",
            td.quill_inertia,
            "with top_drive.motor_inertia = 0 must be positive: a drive without inertia cannot be integrated with its speed loop".to_string(),
        ));
    }
    Ok(td)
}

/// The drawworks, which needs the top on the hook.
fn drawworks(set: &ParamSet, top: &Top) -> Result<DrawworksParams, ParamError> {
    let k = |f: &str| format!("drawworks.{f}");
    let dw = DrawworksParams {
        enabled: set.bool(&k("enabled")),
        line_stiffness: set.f64(&k("line_stiffness")),
        line_damping: set.f64(&k("line_damping")),
        mode: set.choice(&k("mode"), &HoistMode::NAMES),
        block_velocity: set.f64(&k("block_velocity")),
        max_block_velocity: set.f64(&k("max_block_velocity")),
        max_block_acceleration: set.f64(&k("max_block_acceleration")),
        wob_setpoint: set.f64(&k("wob_setpoint")),
        rop_limit: set.f64(&k("rop_limit")),
        max_wob: set.f64(&k("max_wob")),
        max_rop: set.f64(&k("max_rop")),
        auto_driller_time_constant: set.f64(&k("auto_driller_time_constant")),
        auto_driller_design_speed: set.f64(&k("auto_driller_design_speed")),
        tare: set.f64(&k("tare")),
    };
    if dw.enabled && top.axial != TopAxial::HookLoad {
        return Err(ParamError::Invalid {
            key: k("enabled"),
            value: "true".into(),
            reason: "needs top.axial = hook_load (the drill line carries the top of the string)"
                .into(),
        });
    }
    let rated = [
        (
            "block_velocity",
            dw.block_velocity.abs(),
            "max_block_velocity",
            dw.max_block_velocity,
            "m/s",
        ),
        ("wob_setpoint", dw.wob_setpoint, "max_wob", dw.max_wob, "N"),
        ("rop_limit", dw.rop_limit, "max_rop", dw.max_rop, "m/s"),
    ];
    for (key, v, limit, max, unit) in rated {
        if v > max {
            return Err(invalid(
                &k(key),
                v,
                format!("exceeds the rated drawworks.{limit} = {max:?} {unit}"),
            ));
        }
    }
    Ok(dw)
}

/// The scripted incidents named in `incidents.names`.
fn incidents(set: &ParamSet, string: &StringParams) -> Result<Vec<ScriptedIncident>, ParamError> {
    let names = members(set, &spec::INCIDENTS)?;
    let mut out = Vec::new();
    for name in &names {
        let k = |f: &str| format!("incidents.{name}.{f}");
        let (kind, sensor, failure) = (
            set.str(&k("kind")),
            set.str(&k("sensor")),
            set.str(&k("failure")),
        );
        let fields = crate::rig::incidents::IncidentFields {
            kind: &kind,
            value: set.f64(&k("value")),
            depth: set.f64(&k("depth")),
            direction: set.f64(&k("direction")),
            sensor: &sensor,
            failure: &failure,
        };
        let incident = crate::rig::incidents::Incident::parse(
            &format!("incidents.{name}"),
            &fields,
            string.length,
        )
        .map_err(|e| ParamError::Invalid {
            key: e.field,
            value: e.value,
            reason: format!("allowed is {}", e.allowed),
        })?;
        out.push(ScriptedIncident {
            name: name.clone(),
            time: set.f64(&k("time")),
            incident,
        });
    }
    // Stable: incidents at the same time keep the order of incidents.names.
    out.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(out)
}

/// The top's conditions, inputs and rated limits.
fn top(set: &ParamSet) -> Result<Top, ParamError> {
    let top = Top {
        axial: set.choice(
            "top.axial",
            &[
                ("held", TopAxial::Held),
                ("free", TopAxial::Free),
                ("hook_load", TopAxial::HookLoad),
            ],
        ),
        lateral: set.choice(
            "top.lateral",
            &[
                ("pinned", TopLateral::Pinned),
                ("free", TopLateral::Free),
                ("clamped", TopLateral::Clamped),
            ],
        ),
        torsional: set.choice(
            "top.torsional",
            &[
                ("driven", TopTorsional::Driven),
                ("held", TopTorsional::Held),
                ("free", TopTorsional::Free),
            ],
        ),
        surface_torque: set.f64("top.surface_torque"),
        hook_load: set.f64("top.hook_load"),
        max_surface_torque: set.f64("top.max_surface_torque"),
        max_hook_load: set.f64("top.max_hook_load"),
    };
    if top.surface_torque.abs() > top.max_surface_torque {
        return Err(invalid(
            "top.surface_torque",
            top.surface_torque,
            format!(
                "exceeds the rated top.max_surface_torque = {:?} N m",
                top.max_surface_torque
            ),
        ));
    }
    if top.hook_load > top.max_hook_load {
        return Err(invalid(
            "top.hook_load",
            top.hook_load,
            format!(
                "exceeds the rated top.max_hook_load = {:?} N",
                top.max_hook_load
            ),
        ));
    }
    Ok(top)
}

/// The bit's conditions and load.
fn bit(set: &ParamSet, string: &StringParams) -> Result<Bit, ParamError> {
    let bit = Bit {
        axial: set.choice(
            "bit.axial",
            &[
                ("free", BitAxial::Free),
                ("held", BitAxial::Held),
                ("load", BitAxial::Load),
                ("rock", BitAxial::Rock),
            ],
        ),
        lateral: set.choice(
            "bit.lateral",
            &[("pinned", BitLateral::Pinned), ("free", BitLateral::Free)],
        ),
        torsional: set.choice(
            "bit.torsional",
            &[("held", BitTorsional::Held), ("free", BitTorsional::Free)],
        ),
        axial_load: set.f64("bit.axial_load"),
        cg_offset: set.f64("bit.cg_offset"),
        radius: set.f64("bit.radius"),
    };
    let bottom = string.bottom();
    if bit.cg_offset.abs() >= bottom.outer_diameter / 2.0 {
        return Err(invalid(
            "bit.cg_offset",
            bit.cg_offset,
            format!(
                "must lie inside the bottom section ({}), |offset| < outer radius {:?} m",
                bottom.name,
                bottom.outer_diameter / 2.0
            ),
        ));
    }
    Ok(bit)
}

/// The bit-rock law and the thesis's resistant torque.
fn rock(set: &ParamSet) -> Result<Rock, ParamError> {
    let rock = Rock {
        thesis_torque: set
            .bool("rock.thesis_torque.enabled")
            .then(|| ThesisTorque {
                start_time: set.f64("rock.thesis_torque.start_time"),
                mean: set.f64("rock.thesis_torque.mean"),
                amplitude: set.f64("rock.thesis_torque.amplitude"),
                harmonic: set.i64("rock.thesis_torque.harmonic") as u32,
            }),
        regularization_speed: set.f64("rock.regularization_speed"),
        intrinsic_specific_energy: set.f64("rock.intrinsic_specific_energy"),
        cutting_force_ratio: set.f64("rock.cutting_force_ratio"),
        contact_strength: set.f64("rock.contact_strength"),
        wearflat_length: set.f64("rock.wearflat_length"),
        friction_coefficient: set.f64("rock.friction_coefficient"),
        velocity_weakening: set.bool("rock.velocity_weakening").then(|| {
            (
                set.f64("rock.dynamic_friction_coefficient"),
                set.f64("rock.weakening_speed"),
            )
        }),
        bit_geometry: set.f64("rock.bit_geometry"),
        contact_stiffness: set.f64("rock.contact_stiffness"),
        contact_damping: set.f64("rock.contact_damping"),
    };
    Ok(rock)
}

/// With wall contact, a stabilizer with clearance must reach nearer the
/// wall than the tube it sits on (else the tube touches first and the
/// stabilizer is larger than the hole allows it to act).
fn stabilizers_in_hole(
    s: &Stabilizers,
    string: &StringParams,
    well: &Well,
) -> Result<(), ParamError> {
    if well.wall.is_none() || s.clearance == 0.0 {
        return Ok(());
    }
    for &d in &s.depths {
        let mut top = 0.0;
        let section = string.sections.iter().find(|sec| {
            top += sec.length;
            d <= top
        });
        let Some(sec) = section else { continue };
        let contact = sec.contact_diameter();
        let hole = well.hole.diameter(d);
        let tube = (hole - contact) / 2.0;
        if s.clearance >= tube {
            return Err(ParamError::Invalid {
                key: "stabilizers.clearance".into(),
                value: Value::Float(s.clearance).to_string(),
                reason: format!(
                    "is not below the clearance of section `{}` itself at the stabilizer at {d:?} m ({tube:?} m: hole {hole:?} m, contact diameter {contact:?} m), so its blades would not reach the wall before the tube does; allowed with well.wall_contact: below {tube:?} m",
                    sec.name
                ),
            });
        }
    }
    Ok(())
}

/// The stabilizers: where, how stiff, what clearance.
fn stabilizers(set: &ParamSet, string: &StringParams) -> Result<Stabilizers, ParamError> {
    let stabilizers = Stabilizers {
        depths: set.f64_list("stabilizers.depths"),
        stiffness: set.f64("stabilizers.stiffness"),
        damping: set.f64("stabilizers.damping"),
        clearance: set.f64("stabilizers.clearance"),
    };
    let depths_text = Value::FloatList(stabilizers.depths.clone()).to_string();
    if stabilizers.depths.len() > string.segments {
        return Err(ParamError::Invalid {
            key: "stabilizers.depths".into(),
            value: format!("a list of {} depths", stabilizers.depths.len()),
            reason: format!(
                "more stabilizers than bodies (string.segments = {}): each stabilizer supports the body at its depth, and a rigid body is held by one support as well as by several; allowed are at most {} stabilizers",
                string.segments, string.segments
            ),
        });
    }
    for (i, d) in stabilizers.depths.iter().enumerate() {
        if *d <= 0.0 || *d > string.length {
            return Err(ParamError::Invalid {
                key: "stabilizers.depths".into(),
                value: depths_text,
                reason: format!(
                    "depth {d:?} m is outside the string (0, {:?}] m: a stabilizer below the bit or at the top",
                    string.length
                ),
            });
        }
        if i > 0 && *d <= stabilizers.depths[i - 1] {
            return Err(ParamError::Invalid {
                key: "stabilizers.depths".into(),
                value: depths_text,
                reason: "depths must be strictly increasing".into(),
            });
        }
    }
    Ok(stabilizers)
}

/// The step and the Newton iteration.
fn numerics(set: &ParamSet) -> Result<Numerics, ParamError> {
    let simulation = Numerics {
        time_step: set.f64("simulation.time_step"),
        max_iterations: set.i64("simulation.max_iterations") as usize,
        tolerance: set.f64("simulation.tolerance"),
    };
    Ok(simulation)
}

/// The highest VARD frequency a step of `time_step` seconds resolves: 5
/// steps per period. The check below and the defaults that follow the step
/// (`ParamSet::value`) both use it, so a default always passes the check.
pub(super) fn vard_frequency_bound(time_step: f64) -> f64 {
    0.2 / time_step
}

/// The VARD tool and its rated limits.
fn vard(set: &ParamSet, string: &StringParams, simulation: &Numerics) -> Result<Vard, ParamError> {
    let vard = Vard {
        enabled: set.bool("vard.enabled"),
        amplitude: set.f64("vard.amplitude"),
        frequency: set.f64("vard.frequency"),
        depth: set.f64("vard.depth"),
        max_amplitude: set.f64("vard.max_amplitude"),
        max_frequency: set.f64("vard.max_frequency"),
    };
    if vard.depth > string.length {
        return Err(invalid(
            "vard.depth",
            vard.depth,
            format!("is below the bit (string.length = {:?} m)", string.length),
        ));
    }
    if vard.amplitude > vard.max_amplitude {
        return Err(invalid(
            "vard.amplitude",
            vard.amplitude,
            format!("exceeds vard.max_amplitude = {:?} N", vard.max_amplitude),
        ));
    }
    if vard.frequency > vard.max_frequency {
        return Err(invalid(
            "vard.frequency",
            vard.frequency,
            format!("exceeds vard.max_frequency = {:?} Hz", vard.max_frequency),
        ));
    }
    let nyquist_guard = vard_frequency_bound(simulation.time_step);
    if vard.max_frequency > nyquist_guard {
        return Err(invalid(
            "vard.max_frequency",
            vard.max_frequency,
            format!(
                "must be at most 0.2 / simulation.time_step = {nyquist_guard:?} Hz (5 steps per period)"
            ),
        ));
    }
    Ok(vard)
}

/// The members of a named group, each given field of which must belong to
/// a listed member.
fn members(set: &ParamSet, group: &spec::Group) -> Result<Vec<String>, ParamError> {
    let names = set.members(group);
    for key in set.given_keys() {
        if let Some((g, name, _)) = spec::group_of(key) {
            if g.prefix == group.prefix && !names.iter().any(|n| n == name) {
                return Err(ParamError::Invalid {
                    key: key.clone(),
                    value: set.value(key).to_string(),
                    reason: format!(
                        "`{name}` is not listed in {} = {}",
                        group.names_key(),
                        set.value(&group.names_key())
                    ),
                });
            }
        }
    }
    Ok(names)
}

/// The scripted loads named in `loads.names`.
fn loads(set: &ParamSet, string: &StringParams) -> Result<Vec<ScriptedLoad>, ParamError> {
    let mut loads = Vec::new();
    let names = members(set, &spec::LOADS)?;
    for name in &names {
        let k = |f: &str| format!("loads.{name}.{f}");
        let load = ScriptedLoad {
            name: name.clone(),
            kind: set.choice(
                &k("kind"),
                &[("force", LoadKind::Force), ("torque", LoadKind::Torque)],
            ),
            profile: set.choice(
                &k("profile"),
                &[
                    ("impulse", LoadProfile::Impulse),
                    ("step", LoadProfile::Step),
                    ("harmonic", LoadProfile::Harmonic),
                ],
            ),
            depth: set.f64(&k("depth")),
            axis: set.choice(
                &k("direction"),
                &[("x", Axis::X), ("y", Axis::Y), ("z", Axis::Z)],
            ),
            magnitude: set.f64(&k("magnitude")),
            start_time: set.f64(&k("start_time")),
            duration: set.f64(&k("duration")),
            frequency: set.f64(&k("frequency")),
        };
        if load.depth > string.length {
            return Err(invalid(
                &k("depth"),
                load.depth,
                format!("is below the bit (string.length = {:?} m)", string.length),
            ));
        }
        if load.profile == LoadProfile::Impulse && load.duration <= 0.0 {
            return Err(invalid(
                &k("duration"),
                load.duration,
                "an impulse needs a positive duration".into(),
            ));
        }
        loads.push(load);
    }
    Ok(loads)
}

/// The initial state.
fn initial(set: &ParamSet) -> Result<Initial, ParamError> {
    let initial = Initial {
        angular_velocity: set.f64("initial.angular_velocity"),
        static_equilibrium: set.bool("initial.static_equilibrium"),
    };
    Ok(initial)
}

/// The ROS node's settings.
fn node(set: &ParamSet) -> Result<NodeParams, ParamError> {
    let node = NodeParams {
        publish_rate: set.f64("node.publish_rate"),
        clock_rate: set.f64("node.clock_rate"),
        kpi_window: set.f64("node.kpi_window"),
        diagnostics_rate: set.f64("node.diagnostics_rate"),
        real_time_factor: check_real_time_factor(set.f64("node.real_time_factor"))?,
        start_paused: set.bool("node.start_paused"),
        frame_id: set.str("node.frame_id"),
        marker_rate: set.f64("node.marker_rate"),
        marker_lateral_scale: set.f64("node.marker_lateral_scale"),
        record: set.bool("node.record"),
        record_path: set.str("node.record_path"),
    };
    Ok(node)
}
