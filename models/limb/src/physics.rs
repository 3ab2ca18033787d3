//! The elbow mechanics, pure (no FMI): inertia, torques, equation of motion,
//! musculotendon geometry and the minimum-jerk flexion profile.
//!
//! Convention: `theta` is the elbow flexion angle, 0 = full extension, positive =
//! flexion. The upper arm points `shoulder_angle` away from the downward vertical
//! (0: hanging along the trunk), so the forearm makes `theta + shoulder_angle` with
//! the downward vertical and gravity pulls it back towards extension:
//! `tau_g = -(m_f r_f + m_L r_L) g sin(theta + shoulder_angle)`.

/// Parameters of the limb (SI units, angles in rad).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LimbParams {
    pub forearm_mass: f64,
    pub forearm_com: f64,
    pub forearm_inertia: f64,
    pub load_mass: f64,
    pub load_distance: f64,
    pub damping: f64,
    pub moment_arm: f64,
    pub gravity: f64,
    pub shoulder_angle: f64,
    pub reference_angle: f64,
    pub reference_length: f64,
    pub initial_angle: f64,
    pub initial_velocity: f64,
    pub min_angle: f64,
    pub max_angle: f64,
    pub limit_stiffness: f64,
    pub limit_damping: f64,
    pub final_angle: f64,
    pub motion_start: f64,
    pub motion_duration: f64,
}

impl LimbParams {
    /// Moment of inertia about the elbow (parallel-axis theorem; the hand load is a
    /// point mass).
    pub fn inertia(&self) -> f64 {
        self.forearm_inertia
            + self.forearm_mass * self.forearm_com * self.forearm_com
            + self.load_mass * self.load_distance * self.load_distance
    }

    /// First mass moment `m_f r_f + m_L r_L` [kg m].
    pub fn mass_moment(&self) -> f64 {
        self.forearm_mass * self.forearm_com + self.load_mass * self.load_distance
    }

    /// Gravity torque about the elbow (positive = flexing).
    pub fn gravity_torque(&self, theta: f64) -> f64 {
        -self.mass_moment() * self.gravity * (theta + self.shoulder_angle).sin()
    }

    /// Potential energy of gravity, zero with the forearm horizontal.
    pub fn potential_energy(&self, theta: f64) -> f64 {
        -self.mass_moment() * self.gravity * (theta + self.shoulder_angle).cos()
    }

    /// Kinetic + potential energy.
    pub fn energy(&self, theta: f64, omega: f64) -> f64 {
        0.5 * self.inertia() * omega * omega + self.potential_energy(theta)
    }

    /// Joint-limit penalty torque: a spring-damper outside `[min_angle, max_angle]`
    /// that only pushes back into the range (never pulls), zero inside.
    pub fn limit_torque(&self, theta: f64, omega: f64) -> f64 {
        if self.limit_stiffness <= 0.0 {
            return 0.0;
        }
        if theta < self.min_angle {
            (self.limit_stiffness * (self.min_angle - theta) - self.limit_damping * omega).max(0.0)
        } else if theta > self.max_angle {
            (-self.limit_stiffness * (theta - self.max_angle) - self.limit_damping * omega).min(0.0)
        } else {
            0.0
        }
    }

    /// Net torque other than the muscle's.
    pub fn passive_torque(&self, theta: f64, omega: f64) -> f64 {
        self.gravity_torque(theta) + self.limit_torque(theta, omega) - self.damping * omega
    }

    /// Angular acceleration of the dynamic mode:
    /// `I theta'' = r_m FT + tau_g + tau_lim - c omega`.
    pub fn acceleration(&self, theta: f64, omega: f64, tendon_force: f64) -> f64 {
        (self.moment_arm * tendon_force + self.passive_torque(theta, omega)) / self.inertia()
    }

    /// Inverse dynamics: the tendon force giving acceleration `alpha` at `(theta, omega)`.
    pub fn required_tendon_force(&self, theta: f64, omega: f64, alpha: f64) -> f64 {
        (self.inertia() * alpha - self.passive_torque(theta, omega)) / self.moment_arm
    }

    /// Musculotendon length `L = L0 - r_m (theta - theta0)` (flexion shortens the flexor).
    pub fn length(&self, theta: f64) -> f64 {
        self.reference_length - self.moment_arm * (theta - self.reference_angle)
    }

    /// `dL/dt = -r_m omega`.
    pub fn length_rate(&self, omega: f64) -> f64 {
        -self.moment_arm * omega
    }

    /// Minimum-jerk flexion (Flash and Hogan 1985) from `initial_angle` to
    /// `final_angle` over `[motion_start, motion_start + motion_duration]`:
    /// `theta = theta_s + (theta_e - theta_s) (10 s^3 - 15 s^4 + 6 s^5)`,
    /// `s = (t - t_s) / T` clamped to [0, 1]. Returns `(theta, omega, alpha)`;
    /// velocity and acceleration vanish at both ends (C2 in time).
    pub fn prescribed(&self, t: f64) -> (f64, f64, f64) {
        let d = self.final_angle - self.initial_angle;
        let big_t = self.motion_duration;
        let s = (t - self.motion_start) / big_t;
        if s <= 0.0 {
            return (self.initial_angle, 0.0, 0.0);
        }
        if s >= 1.0 {
            return (self.final_angle, 0.0, 0.0);
        }
        let s2 = s * s;
        let s3 = s2 * s;
        let pos = s3 * (10.0 - 15.0 * s + 6.0 * s2);
        let vel = 30.0 * s2 * (1.0 - s) * (1.0 - s);
        let acc = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
        (
            self.initial_angle + d * pos,
            d * vel / big_t,
            d * acc / (big_t * big_t),
        )
    }

    /// Cross-parameter validity, checked when initialisation ends.
    pub fn validate(&self, prescribed: bool) -> Result<(), String> {
        if self.forearm_mass <= 0.0 {
            return Err(format!("forearmMass = {} must be > 0", self.forearm_mass));
        }
        if self.moment_arm <= 0.0 {
            return Err(format!("momentArm = {} must be > 0", self.moment_arm));
        }
        if self.inertia() <= 0.0 {
            return Err("the moment of inertia about the elbow must be > 0".into());
        }
        if self.min_angle >= self.max_angle {
            return Err(format!(
                "minAngle = {} must be < maxAngle = {}",
                self.min_angle, self.max_angle
            ));
        }
        if self.motion_duration <= 0.0 {
            return Err(format!(
                "motionDuration = {} must be > 0",
                self.motion_duration
            ));
        }
        let (name, angle) = if prescribed {
            ("finalAngle", self.final_angle.max(self.initial_angle))
        } else {
            ("maxAngle", self.max_angle.max(self.initial_angle))
        };
        let l = self.length(angle);
        if l <= 0.0 {
            return Err(format!(
                "the musculotendon length at {name} = {angle} rad would be {l} m (must stay > 0): lower momentArm or raise lengthAtReferenceAngle"
            ));
        }
        Ok(())
    }
}
