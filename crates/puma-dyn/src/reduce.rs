//! Derived models: joints locked at given positions (the paper's wrist-locked PUMA), and a
//! payload on the end effector.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::model::{
    check_body, check_finite, check_inertia, joint_transform, Frame, JointSpec, Model, ModelBuilder,
};
use crate::spatial::{Inertia, Se3};

impl Model {
    /// A reduced model with the listed joints held at the given positions: each locked joint
    /// becomes rigid, its body merges into its parent's, its children hang from the parent, and
    /// its actuator terms are dropped. Frames are kept (re-attached). Gravity and the end
    /// effector carry over.
    pub fn locked(&self, joints: &[(usize, f64)]) -> Result<Model> {
        let n = self.nv();
        let mut value = vec![None; n];
        for &(j, v) in joints {
            if j >= n {
                return Err(Error::IndexOutOfRange {
                    what: "joint",
                    index: j,
                    len: n,
                });
            }
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: format!("locked value of joint {:?}", self.joint_names[j]),
                    value: v,
                });
            }
            value[j] = Some(v);
        }
        // For each old joint: the new joint whose body carries it, and its offset from that frame.
        let mut carrier: Vec<Option<usize>> = vec![None; n];
        let mut offset: Vec<Se3> = vec![Se3::identity(); n];
        let mut out = ModelBuilder::new(self.name.clone());
        out.model.gravity = self.gravity;
        let lift = |parent: Option<usize>, carrier: &[Option<usize>], offset: &[Se3]| match parent {
            Some(p) => (carrier[p], offset[p]),
            None => (None, Se3::identity()),
        };
        for i in 0..n {
            let (new_parent, off) = lift(self.parents[i], &carrier, &offset);
            let placement = off.compose(&self.placements[i]);
            match value[i] {
                Some(v) => {
                    let fixed =
                        placement.compose(&joint_transform(self.kinds[i], &self.axes[i], v));
                    carrier[i] = new_parent;
                    offset[i] = fixed;
                    if let Some(p) = new_parent {
                        out.add_inertia(p, self.inertias[i].transformed(&fixed))?;
                    }
                }
                None => {
                    let idx = out.add_joint(JointSpec {
                        parent: new_parent,
                        placement,
                        ..self.joint_spec(i)
                    })?;
                    carrier[i] = Some(idx);
                    offset[i] = Se3::identity();
                }
            }
        }
        for f in &self.frames {
            let (parent, off) = lift(f.parent, &carrier, &offset);
            out.model.frames.push(Frame {
                name: f.name.clone(),
                parent,
                placement: off.compose(&f.placement),
            });
        }
        let ee = self.end_effector;
        let mut model = out.model;
        model.end_effector = ee;
        Ok(model.specialised())
    }

    /// [`Model::locked`] by joint name.
    pub fn locked_by_name(&self, joints: &[(&str, f64)]) -> Result<Model> {
        let idx: Result<Vec<(usize, f64)>> = joints
            .iter()
            .map(|(n, v)| Ok((self.joint_index(n)?, *v)))
            .collect();
        self.locked(&idx?)
    }

    /// The same model carrying a payload rigidly attached to the end-effector frame: `mass`
    /// (kg), centre of mass `com` and rotational inertia `inertia` about it, both in the
    /// end-effector frame.
    pub fn with_payload(
        &self,
        mass: f64,
        com: Vector3<f64>,
        inertia: Matrix3<f64>,
    ) -> Result<Model> {
        check_finite(|| "payload com".to_string(), com.as_slice())?;
        check_body("payload", mass, &inertia)?;
        let frame = &self.frames[self.end_effector];
        let joint = frame.parent.ok_or_else(|| Error::EndEffectorOnBase {
            frame: frame.name.clone(),
        })?;
        let mut m = self.clone();
        m.inertias[joint] += Inertia::from_com(mass, com, inertia).transformed(&frame.placement);
        check_inertia(
            &m.body_names[joint],
            "inertia with the payload",
            &m.inertias[joint],
        )?;
        Ok(m.specialised())
    }
}
