//! The car on the road (SPEC C1, section 7.1): the car is approximated by one ray per wheel,
//! cast down from the wheel's contact point. The distance from the contact point to the road is
//! 0 when the wheel is on the road, positive above it and negative when it penetrates.
//!
//! Because a penetrating wheel's road point lies *behind* the contact point, a ray from the
//! contact point would have to search both directions; as the text says, the ray's origin is
//! moved back (up) until it is outside the road's bounding volume and the distance is measured
//! from there, so one downward search sees every case. Up is +z; rays go along −z in world
//! space (gravity), not along the car's own down.

use std::f32::consts::TAU;

use glam::{Mat3, Quat, Vec3};

use super::ray::{Ray, RayCast, TriangleMesh};
use super::{check_finite, Error, Result};

/// A procedurally generated hilly road along +x with an analytic height, so tests know where
/// the surface is: `z = hill_height · sin(2π x / hill_length) + bank · y`, for
/// `0 ≤ x ≤ length`, `|y| ≤ width / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HillyRoad {
    /// Length along x (> 0).
    pub length: f32,
    /// Width along y (> 0), centred on y = 0.
    pub width: f32,
    /// Amplitude of the hills (finite).
    pub hill_height: f32,
    /// Distance from one hilltop to the next (> 0).
    pub hill_length: f32,
    /// Cross slope: height gained per unit of +y (finite).
    pub bank: f32,
    /// Grid cells along x (≥ 1).
    pub segments_along: u32,
    /// Grid cells across (≥ 1).
    pub segments_across: u32,
}

impl Default for HillyRoad {
    fn default() -> Self {
        Self {
            length: 100.0,
            width: 8.0,
            hill_height: 2.0,
            hill_length: 25.0,
            bank: 0.05,
            segments_along: 400,
            segments_across: 8,
        }
    }
}

impl HillyRoad {
    /// The analytic surface height at `(x, y)`.
    pub fn height(&self, x: f32, y: f32) -> f32 {
        self.hill_height * (TAU * x / self.hill_length).sin() + self.bank * y
    }

    /// The road as a grid of triangles sampling [`HillyRoad::height`], front faces up.
    ///
    /// Fails with [`Error::InvalidParameter`] for non-positive sizes or zero segments.
    pub fn mesh(&self) -> Result<TriangleMesh> {
        let positive = |what, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    what,
                    value: f64::from(v),
                    expected: "a finite length > 0",
                })
            }
        };
        positive("road length", self.length)?;
        positive("road width", self.width)?;
        positive("road hill_length", self.hill_length)?;
        for (what, v) in [
            ("road hill_height", self.hill_height),
            ("road bank", self.bank),
        ] {
            if !v.is_finite() {
                return Err(Error::InvalidParameter {
                    what,
                    value: f64::from(v),
                    expected: "a finite value",
                });
            }
        }
        let (nx, ny) = (self.segments_along, self.segments_across);
        if nx == 0 || ny == 0 || (u64::from(nx) + 1) * (u64::from(ny) + 1) > u64::from(u32::MAX) {
            return Err(Error::InvalidParameter {
                what: "road segments",
                value: f64::from(nx.min(ny)),
                expected: "at least 1 segment each way, at most 2³² vertices",
            });
        }
        let mut positions = Vec::with_capacity((nx as usize + 1) * (ny as usize + 1));
        for i in 0..=nx {
            let x = self.length * i as f32 / nx as f32;
            for j in 0..=ny {
                let y = self.width * (j as f32 / ny as f32 - 0.5);
                positions.push(Vec3::new(x, y, self.height(x, y)));
            }
        }
        let at = |i: u32, j: u32| i * (ny + 1) + j;
        let mut triangles = Vec::with_capacity(2 * nx as usize * ny as usize);
        for i in 0..nx {
            for j in 0..ny {
                // Counter-clockwise seen from above: normals point up.
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        TriangleMesh::new(positions, triangles)
    }
}

/// A four-wheeled car: wheel contact points on a rectangle in the car's frame (x forward,
/// y left, z up, origin at the rectangle's centre).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Car {
    /// Distance between front and rear axles (> 0).
    pub wheelbase: f32,
    /// Distance between left and right wheels (> 0).
    pub track: f32,
}

impl Car {
    /// Contact points in the car's frame: front left, front right, rear left, rear right.
    pub fn wheel_offsets(&self) -> [Vec3; 4] {
        let (x, y) = (self.wheelbase * 0.5, self.track * 0.5);
        [
            Vec3::new(x, y, 0.0),
            Vec3::new(x, -y, 0.0),
            Vec3::new(-x, y, 0.0),
            Vec3::new(-x, -y, 0.0),
        ]
    }

    fn validate(&self) -> Result<()> {
        for (what, v) in [("car wheelbase", self.wheelbase), ("car track", self.track)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidParameter {
                    what,
                    value: f64::from(v),
                    expected: "a finite length > 0",
                });
            }
        }
        Ok(())
    }
}

/// Where the car is: world = `rotation · local + position`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarPose {
    /// World position of the car frame's origin.
    pub position: Vec3,
    /// Orientation of the car frame.
    pub rotation: Quat,
}

impl CarPose {
    /// The wheels' contact points in world space, in [`Car::wheel_offsets`] order.
    pub fn wheel_positions(&self, car: &Car) -> [Vec3; 4] {
        car.wheel_offsets()
            .map(|offset| self.position + self.rotation * offset)
    }
}

/// One wheel's ray result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelContact {
    /// Signed vertical distance from the wheel's contact point down to the road: 0 on the road,
    /// > 0 above it, < 0 penetrating.
    pub distance: f32,
    /// The road point below (or above, when penetrating) the wheel.
    pub ground: Vec3,
    /// The road triangle's normal, turned to point up.
    pub normal: Vec3,
    /// The road triangle.
    pub triangle: u32,
}

/// Casts the four wheel rays; `None` for a wheel with no road below it (or an empty road).
///
/// Fails with [`Error::InvalidParameter`] for a bad car and [`Error::NonFinite`] for a pose
/// with NaN or infinite components.
pub fn wheel_contacts(
    road: &impl RayCast,
    car: &Car,
    pose: &CarPose,
) -> Result<[Option<WheelContact>; 4]> {
    car.validate()?;
    check_finite("car position", pose.position)?;
    if !pose.rotation.is_finite() {
        return Err(Error::InvalidParameter {
            what: "car rotation",
            value: f64::NAN,
            expected: "a finite quaternion",
        });
    }
    let mut out = [None; 4];
    let Some(bounds) = road.bounds() else {
        return Ok(out);
    };
    // Starting a little above the road's box keeps the origin outside it despite rounding.
    let margin = 1e-3 * bounds.diagonal() + 1e-3;
    let top = bounds.max.z + margin;
    for (slot, wheel) in out.iter_mut().zip(pose.wheel_positions(car)) {
        check_finite("wheel position", wheel)?;
        let start = Vec3::new(wheel.x, wheel.y, wheel.z.max(top));
        let ray = Ray::new(start, -Vec3::Z)?;
        *slot = road.nearest_hit(&ray).map(|hit| WheelContact {
            distance: hit.t - (start.z - wheel.z),
            ground: hit.point,
            normal: if hit.normal.z < 0.0 {
                -hit.normal
            } else {
                hit.normal
            },
            triangle: hit.triangle,
        });
    }
    Ok(out)
}

/// Places `car` on the road at `(x, y)` facing `heading` (radians from +x towards +y): each
/// wheel's contact point is found by a downward ray, the car's forward axis joins the axle
/// midpoints, its up axis is normal to forward and to the line joining the sides' midpoints,
/// and its origin is the mean of the four contacts.
///
/// A tilted car's wheels are horizontally closer together than a level car's, so the rays are
/// recast from the tilted wheels' positions and the pose refitted, [`PLACE_ROUNDS`] times in
/// all. With a twisted road the four contacts are not coplanar; the wheels then sit equally
/// far above and below it.
///
/// Fails with [`Error::WheelOffRoad`] when a wheel has no road below it, and like
/// [`wheel_contacts`] for bad arguments.
pub fn place_car(road: &impl RayCast, car: &Car, x: f32, y: f32, heading: f32) -> Result<CarPose> {
    car.validate()?;
    for (what, v) in [("car x", x), ("car y", y), ("car heading", heading)] {
        if !v.is_finite() {
            return Err(Error::InvalidParameter {
                what,
                value: f64::from(v),
                expected: "a finite number",
            });
        }
    }
    // The z of the pose does not matter: rays start above the road's box anyway.
    let mut pose = CarPose {
        position: Vec3::new(x, y, 0.0),
        rotation: Quat::from_rotation_z(heading),
    };
    for _ in 0..PLACE_ROUNDS {
        pose = fit_to_contacts(road, car, &pose)?;
    }
    Ok(pose)
}

/// How many times [`place_car`] casts the wheel rays and refits the pose. Each round casts
/// from where the previous round's tilt put the wheels; the change between rounds is of the
/// order of the change of slope under the car, so a few rounds suffice on roads that are smooth
/// at the scale of the car (the tests check the wheels against the analytic road).
pub const PLACE_ROUNDS: usize = 4;

fn fit_to_contacts(road: &impl RayCast, car: &Car, pose: &CarPose) -> Result<CarPose> {
    let contacts = wheel_contacts(road, car, pose)?;
    let wheels = pose.wheel_positions(car);
    let mut ground = [Vec3::ZERO; 4];
    for (k, (contact, wheel)) in contacts.iter().zip(wheels).enumerate() {
        ground[k] = contact.map(|c| c.ground).ok_or(Error::WheelOffRoad {
            wheel: k,
            position: wheel,
        })?;
    }
    let [fl, fr, rl, rr] = ground;
    let forward = ((fl + fr) - (rl + rr)).normalize_or_zero();
    let leftward = (fl + rl) - (fr + rr);
    let up = forward.cross(leftward).normalize_or_zero();
    let left = up.cross(forward);
    if forward == Vec3::ZERO || up == Vec3::ZERO {
        // Only a vertical wall under the wheels could do this.
        return Err(Error::WheelOffRoad {
            wheel: 0,
            position: wheels[0],
        });
    }
    Ok(CarPose {
        position: (fl + fr + rl + rr) * 0.25,
        rotation: Quat::from_mat3(&Mat3::from_cols(forward, left, up)).normalize(),
    })
}
